//! Output directories that are never half-written: the files of one run are written into a
//! fresh temporary directory beside the output directory (same parent, `.DIR.tmp-<pid>`) and
//! moved into it only when every one of them was written. On a failure the output directory
//! is as it was, and the temporary directory is removed. Other files already in the output
//! directory are left alone; files of the same names are replaced.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::error::IoError;

/// The files of one run, staged until [`Staging::commit`].
pub(crate) struct Staging {
    /// The output directory as the user named it (for messages and the returned paths).
    dir: PathBuf,
    /// Where it is on disk (symbolic links resolved when it exists).
    target: PathBuf,
    /// The temporary directory the files are written to.
    tmp: PathBuf,
    /// Names of the files written to `tmp`, in order.
    files: Vec<String>,
    /// Ancestors of `target` created to hold `tmp`, innermost first; removed again (when
    /// empty) if the run fails.
    created: Vec<PathBuf>,
    committed: bool,
}

/// The error for an output path that exists and is not a directory.
pub(crate) fn not_a_directory(dir: &Path) -> IoError {
    IoError::Write {
        file: dir.to_path_buf(),
        error: io::Error::new(io::ErrorKind::NotADirectory, "is a file, not a directory"),
    }
}

impl Staging {
    /// Creates the temporary directory for the output directory `dir`.
    pub(crate) fn new(dir: &Path) -> Result<Self, IoError> {
        let fail = |error: io::Error| IoError::Write {
            file: dir.to_path_buf(),
            error,
        };
        let exists = match fs::metadata(dir) {
            Ok(m) if m.is_dir() => true,
            Ok(_) => return Err(not_a_directory(dir)),
            Err(_) => false,
        };
        let target = if exists {
            fs::canonicalize(dir)
        } else {
            std::path::absolute(dir)
        }
        .map_err(fail)?;
        // The temporary directory goes beside the target, so that the files are moved by a
        // rename on one file system; for a root directory it goes inside.
        let (parent, stem) = match (target.parent(), target.file_name()) {
            (Some(parent), Some(name)) => (parent.to_path_buf(), name.to_string_lossy().into()),
            _ => (target.clone(), String::from("hmem")),
        };
        let mut created = Vec::new();
        let mut ancestor = parent.as_path();
        while !ancestor.exists() {
            created.push(ancestor.to_path_buf());
            match ancestor.parent() {
                Some(up) => ancestor = up,
                None => break,
            }
        }
        let mut staging = Self {
            dir: dir.to_path_buf(),
            target,
            tmp: PathBuf::new(),
            files: Vec::new(),
            created,
            committed: false,
        };
        fs::create_dir_all(&parent).map_err(fail)?;
        staging.tmp = match temporary_dir(&parent, &stem) {
            Ok(tmp) => tmp,
            // An existing directory whose parent cannot be written to (`--out .` in a
            // read-only parent, say) holds its temporary directory itself: still one file
            // system, and its name is none of the result files'.
            Err(_) if exists => temporary_dir(&staging.target, "hmem").map_err(fail)?,
            Err(e) => return Err(fail(e)),
        };
        Ok(staging)
    }

    /// Writes the file `name` (to the temporary directory); its errors name `DIR/name`.
    pub(crate) fn write(&mut self, name: &str, contents: &[u8]) -> Result<(), IoError> {
        fs::write(self.tmp.join(name), contents).map_err(|error| IoError::Write {
            file: self.dir.join(name),
            error,
        })?;
        self.files.push(name.to_string());
        Ok(())
    }

    /// Moves the files into the output directory (created if needed) and returns their
    /// paths there. If any cannot be moved, those already moved are put back and the output
    /// directory is as it was.
    pub(crate) fn commit(mut self) -> Result<Vec<PathBuf>, IoError> {
        if fs::symlink_metadata(&self.target).is_err() {
            // A new directory: the temporary directory becomes it, in one rename.
            fs::rename(&self.tmp, &self.target).map_err(|error| IoError::Write {
                file: self.dir.clone(),
                error,
            })?;
        } else {
            self.check_names()?;
            self.move_files()?;
        }
        self.committed = true;
        Ok(self.files.iter().map(|f| self.dir.join(f)).collect())
    }

    /// A directory (or anything else that is not a file) in the way of a result file stops
    /// the run before anything is moved.
    fn check_names(&self) -> Result<(), IoError> {
        if !fs::metadata(&self.target).is_ok_and(|m| m.is_dir()) {
            return Err(not_a_directory(&self.dir));
        }
        for name in &self.files {
            if is_dir(&self.target.join(name)) {
                return Err(IoError::Write {
                    file: self.dir.join(name),
                    error: in_the_way(),
                });
            }
        }
        Ok(())
    }

    /// Moves every file into place, keeping the files it replaces in the temporary directory
    /// until all are moved, so that a failure can be undone.
    fn move_files(&self) -> Result<(), IoError> {
        let old = self.tmp.join(".replaced");
        // (name, the file it replaced) of every file moved so far.
        let mut moved: Vec<(&str, Option<PathBuf>)> = Vec::new();
        for name in &self.files {
            let dest = self.target.join(name);
            let step = || -> io::Result<Option<PathBuf>> {
                if is_dir(&dest) {
                    return Err(in_the_way());
                }
                let backup = if fs::symlink_metadata(&dest).is_ok() {
                    fs::create_dir_all(&old)?;
                    let backup = old.join(name);
                    fs::rename(&dest, &backup)?;
                    Some(backup)
                } else {
                    None
                };
                if let Err(e) = fs::rename(self.tmp.join(name), &dest) {
                    if let Some(b) = &backup {
                        let _ = fs::rename(b, &dest);
                    }
                    return Err(e);
                }
                Ok(backup)
            };
            match step() {
                Ok(backup) => moved.push((name, backup)),
                Err(error) => {
                    for (name, backup) in moved.into_iter().rev() {
                        let dest = self.target.join(name);
                        let _ = match backup {
                            Some(b) => fs::rename(b, &dest),
                            None => fs::remove_file(&dest),
                        };
                    }
                    return Err(IoError::Write {
                        file: self.dir.join(name),
                        error: io::Error::new(
                            error.kind(),
                            format!("{error} (nothing was changed in {})", self.dir.display()),
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

/// Creates `parent/.<stem>.tmp-<pid>` (with a counter if that exists) and returns it.
fn temporary_dir(parent: &Path, stem: &str) -> io::Result<PathBuf> {
    let pid = std::process::id();
    let mut attempt = 0;
    loop {
        let name = match attempt {
            0 => format!(".{stem}.tmp-{pid}"),
            n => format!(".{stem}.tmp-{pid}-{n}"),
        };
        let tmp = parent.join(name);
        match fs::create_dir(&tmp) {
            Ok(()) => return Ok(tmp),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 100 => attempt += 1,
            Err(e) => {
                return Err(io::Error::new(
                    e.kind(),
                    format!(
                        "cannot create the temporary directory {}: {e}",
                        tmp.display()
                    ),
                ));
            }
        }
    }
}

/// True for a directory (not a symbolic link to one, which a rename replaces).
fn is_dir(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok_and(|m| m.is_dir())
}

fn in_the_way() -> io::Error {
    io::Error::new(
        io::ErrorKind::IsADirectory,
        "is a directory, not a file, and cannot be replaced",
    )
}

impl Drop for Staging {
    /// Removes the temporary directory (what is left in it after a commit: the replaced
    /// files) and, after a failure, the directories created to hold it.
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            let _ = fs::remove_dir_all(&self.tmp);
        }
        if !self.committed {
            for dir in &self.created {
                if fs::remove_dir(dir).is_err() {
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_move_that_fails_half_way_puts_back_what_it_replaced() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("a.csv"), "old a").unwrap();
        let mut s = Staging::new(&dir).unwrap();
        s.write("a.csv", b"new a").unwrap();
        s.write("b.csv", b"new b").unwrap();
        s.write("c.csv", b"new c").unwrap();
        // A directory named like the second file: the move stops there, after the first
        // file was moved (commit would refuse it before moving anything).
        fs::create_dir(dir.join("b.csv")).unwrap();
        let e = s.move_files().unwrap_err();
        let shown = e.to_string();
        assert!(shown.contains("b.csv: cannot write"), "{shown}");
        assert!(shown.contains("nothing was changed in"), "{shown}");
        assert_eq!(fs::read_to_string(dir.join("a.csv")).unwrap(), "old a");
        assert!(!dir.join("c.csv").exists());
        drop(s);
        assert_eq!(entries(&dir), ["a.csv", "b.csv"]);
        assert_eq!(
            entries(root.path()),
            ["out"],
            "the temporary directory is gone"
        );
    }

    #[test]
    fn a_failed_run_removes_the_directories_it_created() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("a/b/out");
        let mut s = Staging::new(&dir).unwrap();
        s.write("x.csv", b"x").unwrap();
        assert!(root.path().join("a/b").is_dir());
        drop(s);
        assert!(
            entries(root.path()).is_empty(),
            "{:?}",
            entries(root.path())
        );
    }
}
