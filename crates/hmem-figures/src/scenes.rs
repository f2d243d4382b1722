//! Where a figure's scenes come from: the paper's scenes built into the crate (from
//! `fixtures/scenes/paper/` when it was compiled, so that `hmem figures` works from any
//! directory), or a directory given at run time (`hmem figures --scenes DIR`).

use std::path::{Path, PathBuf};

use hmem_io::{IoError, Scene};

/// The paper's scenes as they were built in: (file name, JSON text).
const BUILT_IN: &[(&str, &str)] = include!(concat!(env!("OUT_DIR"), "/paper_scenes.rs"));

/// A source of scene files by name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Scenes {
    /// The paper's scenes built into hmem.
    BuiltIn,
    /// The scene files in a directory.
    Dir(PathBuf),
}

impl Scenes {
    /// How the scene `file` is named in messages: its path, or for a built-in scene the
    /// path it was built from, marked as such.
    pub fn path(&self, file: &str) -> PathBuf {
        match self {
            Self::BuiltIn => Path::new("fixtures/scenes/paper (built in)").join(file),
            Self::Dir(dir) => dir.join(file),
        }
    }

    /// Reads and parses the scene `file`; its errors name it as [`Self::path`] does.
    pub fn load(&self, file: &str) -> Result<Scene, IoError> {
        match self {
            Self::Dir(dir) => hmem_io::load_scene(dir.join(file)),
            Self::BuiltIn => {
                let name = self.path(file);
                match BUILT_IN.iter().find(|(n, _)| *n == file) {
                    Some((_, text)) => hmem_io::parse_scene(text).map_err(|e| e.in_file(&name)),
                    None => Err(IoError::Read {
                        file: name,
                        error: std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            "not among the scenes built into hmem",
                        ),
                    }),
                }
            }
        }
    }

    /// The names of the built-in scenes.
    pub fn built_in() -> impl Iterator<Item = &'static str> {
        BUILT_IN.iter().map(|(n, _)| *n)
    }
}
