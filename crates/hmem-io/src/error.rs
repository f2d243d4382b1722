//! The one error type of the crate: what went wrong with a scene file or a result file.

use std::fmt;
use std::path::{Path, PathBuf};

use thiserror::Error;

#[derive(Debug, Error)]
pub enum IoError {
    /// The scene is wrong: it does not parse, has a wrong type or unknown key, or a value
    /// breaks a constraint. `path` is the JSON path of the offending field
    /// (e.g. `material.maxwell[0].relaxation_time`; empty for the top level).
    #[error("{}", Located { file: file.as_deref(), path, message })]
    Scene {
        file: Option<PathBuf>,
        path: String,
        message: String,
    },
    /// The scene file (or standard input, named `<stdin>`) cannot be read. The OS error is
    /// part of the message and not a [`std::error::Error::source`], so that printing the
    /// chain of causes (anyhow's `{:#}`) does not repeat it.
    #[error("{}: cannot read the scene: {error}", file.display())]
    Read {
        file: PathBuf,
        error: std::io::Error,
    },
    /// A result file cannot be written (`file` is where it was to go, not the temporary
    /// directory it is staged in); nothing of the output directory was changed. As for
    /// `Read`, the OS error is part of the message only.
    #[error("{}: cannot write: {error}", file.display())]
    Write {
        file: PathBuf,
        error: std::io::Error,
    },
}

/// The name used for scene errors in the rest of the API; there is one enum.
pub type SceneError = IoError;

impl IoError {
    pub(crate) fn scene(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Scene {
            file: None,
            path: path.into(),
            message: message.into(),
        }
    }

    /// Names the scene file in a scene error (errors found after parsing do not know it).
    pub fn in_file(self, name: &Path) -> Self {
        match self {
            Self::Scene { path, message, .. } => Self::Scene {
                file: Some(name.to_path_buf()),
                path,
                message,
            },
            other => other,
        }
    }

    /// The JSON path of the offending field, for a scene error.
    pub fn json_path(&self) -> Option<&str> {
        match self {
            Self::Scene { path, .. } => Some(path),
            _ => None,
        }
    }

    /// The message without file name and path, for a scene error.
    pub fn message(&self) -> Option<&str> {
        match self {
            Self::Scene { message, .. } => Some(message),
            _ => None,
        }
    }

    /// True when the input is at fault (a bad or unreadable scene), not the machine.
    pub fn is_input_error(&self) -> bool {
        matches!(self, Self::Scene { .. } | Self::Read { .. })
    }
}

/// scene.json: at `a.b[0]`: message, leaving out what is not known.
struct Located<'a> {
    file: Option<&'a Path>,
    path: &'a str,
    message: &'a str,
}

impl fmt::Display for Located<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = self.file {
            write!(f, "{}: ", file.display())?;
        }
        if self.path.is_empty() {
            write!(f, "at top level: {}", self.message)
        } else {
            write!(f, "at `{}`: {}", self.path, self.message)
        }
    }
}
