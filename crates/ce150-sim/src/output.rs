//! Output files that appear whole or not at all: written to a temporary file beside the target,
//! flushed to disk, then moved into place. An error, a cancelled run or a panic drops the
//! temporary file; an existing target is kept unless the caller forces.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// A file being written; becomes `target` only on [`AtomicFile::commit`].
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    tmp: PathBuf,
    force: bool,
    writer: Option<BufWriter<File>>,
}

/// Why an output could not be written, with the path in the message.
#[derive(Debug)]
pub struct OutputError {
    /// The target path.
    pub path: PathBuf,
    /// What failed.
    pub error: io::Error,
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.error.kind() == io::ErrorKind::AlreadyExists {
            write!(
                f,
                "{} exists; not overwritten (pass --force to replace it)",
                self.path.display()
            )
        } else {
            write!(f, "cannot write {}: {}", self.path.display(), self.error)
        }
    }
}

impl std::error::Error for OutputError {}

static COUNTER: AtomicU32 = AtomicU32::new(0);

impl AtomicFile {
    /// Starts writing `target`. Fails at once if `target` exists and `force` is false, so a
    /// long run does not end in a refusal.
    pub fn create(target: &Path, force: bool) -> Result<Self, OutputError> {
        let err = |error| OutputError {
            path: target.to_path_buf(),
            error,
        };
        if !force && target.symlink_metadata().is_ok() {
            return Err(err(io::Error::from(io::ErrorKind::AlreadyExists)));
        }
        let name = target.file_name().ok_or_else(|| {
            err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "not a file name",
            ))
        })?;
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(
            ".{}.{}-{n}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(err)?;
        Ok(Self {
            target: target.to_path_buf(),
            tmp,
            force,
            writer: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The target path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The temporary file's path (for tests and messages).
    pub fn temporary(&self) -> &Path {
        &self.tmp
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        self.writer.as_mut().expect("present until commit")
    }

    /// Flushes, syncs and moves the file into place. Without `force`, an existing target
    /// (created meanwhile by someone else) is kept and this fails.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let err = |error| OutputError {
            path: self.target.clone(),
            error,
        };
        let w = self.writer.take().expect("present until commit");
        let file = w.into_inner().map_err(|e| err(e.into_error()))?;
        file.sync_all().map_err(err)?;
        drop(file);
        if self.force {
            std::fs::rename(&self.tmp, &self.target).map_err(err)?;
        } else {
            // A hard link fails if the target exists: no window in which it could be clobbered.
            match std::fs::hard_link(&self.tmp, &self.target) {
                Ok(()) => {
                    let _ = std::fs::remove_file(&self.tmp);
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => return Err(err(e)),
                // File systems without hard links: check, then rename.
                Err(_) if self.target.symlink_metadata().is_err() => {
                    std::fs::rename(&self.tmp, &self.target).map_err(err)?;
                }
                Err(e) => return Err(err(e)),
            }
        }
        Ok(self.target.clone())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Not committed (error, cancel or panic): nothing half-written stays behind.
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `target` atomically.
pub fn write_file(target: &Path, bytes: &[u8], force: bool) -> Result<PathBuf, OutputError> {
    let mut f = AtomicFile::create(target, force)?;
    f.writer().write_all(bytes).map_err(|error| OutputError {
        path: target.to_path_buf(),
        error,
    })?;
    f.commit()
}

/// `dir/stem.ext`, or `dir/stem-2.ext`, `-3`, … : the first name not taken, for default output
/// paths the user did not choose (so a second run neither fails nor overwrites).
pub fn unused_path(dir: &Path, stem: &str, ext: &str) -> PathBuf {
    let first = dir.join(format!("{stem}.{ext}"));
    if first.symlink_metadata().is_err() {
        return first;
    }
    (2u32..)
        .map(|i| dir.join(format!("{stem}-{i}.{ext}")))
        .find(|p| p.symlink_metadata().is_err())
        .expect("some index is free")
}
