//! Output files that appear whole or not at all: written to a temporary file beside the target,
//! flushed to disk, then moved into place. An error, a cancelled run or a panic drops the
//! temporary file; an existing target is kept unless the caller forces.
//!
//! Only regular files are ever replaced. A target that is (or links to) a character device or a
//! FIFO (`/dev/null`, `/dev/stdout` into a pipe) is written through, as `cat > target` would; a
//! symbolic link to anything else, a directory or a socket is refused before any work.
//!
//! A process killed outright (SIGKILL) cannot remove its temporary (`.NAME.PID-N.tmp`); the next
//! output written into the same folder removes the temporaries of processes that no longer run.

use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use mcap::write::NoSeek;
use nix::errno::Errno;

use crate::file::one_line;
use nix::fcntl::{Flock, FlockArg, OFlag};

/// A file being written; becomes `target` only on [`AtomicFile::commit`].
#[derive(Debug)]
pub struct AtomicFile {
    target: PathBuf,
    /// The temporary, or `None` when writing through to a device or FIFO.
    tmp: Option<PathBuf>,
    force: bool,
    writer: Option<Sink>,
    /// A default name (`dir/stem.ext`): if another run takes it first, the next free one.
    default_name: Option<(PathBuf, String, String)>,
    /// The target reserved for this writer while it runs.
    reservation: Option<Reservation>,
}

/// A target reserved by one writer, from before its run until its commit: `.NAME.lock` beside
/// it, held with `flock` (and naming the writer's process id for messages). A second writer of
/// the same target is refused at once, before its run, while the first holds it; the kernel
/// releases the hold when a writer dies, however it dies, so a left-over lock file is simply
/// taken over. Unlike process ids, this holds across PID namespaces and on shared file systems.
#[derive(Debug)]
struct Reservation {
    path: PathBuf,
    _held: Flock<File>,
}

/// What a reservation file says, first: so only ours are ever cleaned up.
const LOCK_MARK: &str = "ce150-sim reservation, process ";

fn lock_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.lock"))
}

/// Whether a reservation file is held by a live writer.
fn held(lock: &Path) -> bool {
    let Ok(f) = File::open(lock) else {
        return false;
    };
    match Flock::lock(f, FlockArg::LockExclusiveNonblock) {
        Ok(_released_on_drop) => false,
        Err((_, e)) => e == Errno::EWOULDBLOCK,
    }
}

impl Reservation {
    fn take(dir: &Path, name: &str) -> io::Result<Self> {
        use std::os::unix::fs::MetadataExt;
        let path = lock_path(dir, name);
        for _ in 0..5 {
            let f = File::options()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)?;
            let mut lock = match Flock::lock(f, FlockArg::LockExclusiveNonblock) {
                Ok(lock) => lock,
                Err((_, Errno::EWOULDBLOCK)) => {
                    let who = std::fs::read_to_string(&path).unwrap_or_default();
                    let pid = who.strip_prefix(LOCK_MARK).map_or("?", str::trim);
                    return Err(io::Error::new(
                        io::ErrorKind::ResourceBusy,
                        format!("is being written by another run (process {pid})"),
                    ));
                }
                Err((_, e)) => return Err(io::Error::from(e)),
            };
            // The file may have been removed (a writer finishing) between the open and the
            // lock: then this lock holds nothing, and the path is tried again.
            let same = match (lock.metadata(), std::fs::metadata(&path)) {
                (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
            let written = lock
                .set_len(0)
                .and_then(|()| write!(lock, "{LOCK_MARK}{}", std::process::id()));
            if let Err(e) = written {
                let _ = std::fs::remove_file(&path);
                return Err(e);
            }
            return Ok(Self { path, _held: lock });
        }
        Err(io::Error::new(
            io::ErrorKind::ResourceBusy,
            "is being written by another run",
        ))
    }
}

impl Drop for Reservation {
    fn drop(&mut self) {
        // Removed while still held, so no other writer can take a file about to disappear.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Where the bytes go until commit: the temporary file, or straight through to a device or FIFO.
pub enum Sink {
    /// The temporary file.
    File(BufWriter<File>),
    /// A stream target (a device or FIFO), written as the bytes come: it cannot seek, so the
    /// MCAP writer is told not to (see [`Sink::seekable`]) and buffers only the open chunk.
    Stream(NoSeek<BufWriter<File>>),
}

impl std::fmt::Debug for Sink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.seekable() {
            "Sink::File"
        } else {
            "Sink::Stream"
        })
    }
}

impl Sink {
    /// Whether the sink can seek (a file) or only append (a device or FIFO).
    pub fn seekable(&self) -> bool {
        matches!(self, Self::File(_))
    }
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Self::File(w) => w.write(buf),
            Self::Stream(w) => w.write(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Self::File(w) => w.flush(),
            Self::Stream(w) => w.flush(),
        }
    }
}

impl Seek for Sink {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match self {
            Self::File(w) => w.seek(pos),
            Self::Stream(w) => w.seek(pos),
        }
    }
}

/// What is at a target path already.
enum Existing {
    Nothing,
    RegularFile,
    /// A character device or FIFO, possibly through a symbolic link: written through.
    Stream,
    /// Refused whatever `force` says, with why.
    Refused(&'static str),
}

fn existing(target: &Path) -> Existing {
    use std::os::unix::fs::FileTypeExt;
    let Ok(link) = target.symlink_metadata() else {
        return Existing::Nothing;
    };
    let Ok(meta) = target.metadata() else {
        return Existing::Refused("is a dangling symbolic link; not replaced");
    };
    let ty = meta.file_type();
    if ty.is_char_device() || ty.is_fifo() {
        Existing::Stream
    } else if link.file_type().is_symlink() {
        Existing::Refused("is a symbolic link; not replaced")
    } else if ty.is_file() {
        Existing::RegularFile
    } else if ty.is_dir() {
        Existing::Refused("is a directory")
    } else {
        Existing::Refused("is not a regular file; not replaced")
    }
}

/// Removes the temporaries (`.NAME.PID-N.tmp`) and reservation files (`.NAME.lock`) in `dir`
/// whose writer is gone: a temporary whose target has no reservation held, a reservation file
/// of ours that no one holds. A writer killed outright (SIGKILL) leaves both; nothing of a live
/// writer is touched, whatever its process id or namespace.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        if let Some(target) = temporary_target(name) {
            if !held(&lock_path(dir, target)) {
                let _ = std::fs::remove_file(e.path());
            }
        } else if name.starts_with('.') && name.ends_with(".lock") {
            let ours = std::fs::read_to_string(e.path()).is_ok_and(|s| s.starts_with(LOCK_MARK));
            if ours && !held(&e.path()) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// The target name in a temporary's name `.NAME.PID-N.tmp`, if it is one.
fn temporary_target(name: &str) -> Option<&str> {
    temporary_pid(name)?;
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (head, _) = rest.rsplit_once('-')?;
    Some(head.rsplit_once('.')?.0)
}

/// The process id in a temporary's name `.NAME.PID-N.tmp`, if it is one.
fn temporary_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (head, n) = rest.rsplit_once('-')?;
    let (_, pid) = head.rsplit_once('.')?;
    n.parse::<u32>().ok()?;
    pid.parse().ok()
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
                one_line(&self.path.display().to_string())
            )
        } else {
            let path = self.path.display().to_string();
            write!(f, "cannot write {}: {}", one_line(&path), self.error)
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
        match existing(target) {
            Existing::Nothing => {}
            Existing::RegularFile if force => {}
            Existing::RegularFile => {
                return Err(err(io::Error::from(io::ErrorKind::AlreadyExists)));
            }
            Existing::Stream => {
                // Non-blocking, so a FIFO without a reader fails at once (ENXIO) instead of
                // blocking in `open` with the signals restarting it; then blocking writes.
                use std::os::unix::fs::OpenOptionsExt;
                let file = File::options()
                    .write(true)
                    .custom_flags(OFlag::O_NONBLOCK.bits())
                    .open(target)
                    .map_err(|e| {
                        if e.raw_os_error() == Some(Errno::ENXIO as i32) {
                            err(io::Error::new(
                                io::ErrorKind::InvalidInput,
                                "is a FIFO with no reader",
                            ))
                        } else {
                            err(e)
                        }
                    })?;
                nix::fcntl::fcntl(&file, nix::fcntl::FcntlArg::F_SETFL(OFlag::empty()))
                    .map_err(|e| err(io::Error::from(e)))?;
                return Ok(Self {
                    target: target.to_path_buf(),
                    tmp: None,
                    force,
                    writer: Some(Sink::Stream(NoSeek::new(BufWriter::with_capacity(
                        1 << 16,
                        file,
                    )))),
                    default_name: None,
                    reservation: None,
                });
            }
            Existing::Refused(why) => {
                return Err(err(io::Error::new(io::ErrorKind::InvalidInput, why)));
            }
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
        remove_stale_temporaries(&dir);
        let reservation = Reservation::take(&dir, &name.to_string_lossy()).map_err(err)?;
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
            tmp: Some(tmp),
            force,
            writer: Some(Sink::File(BufWriter::with_capacity(1 << 20, file))),
            default_name: None,
            reservation: Some(reservation),
        })
    }

    /// Starts writing a file under a default name the user did not choose: `dir/stem.ext`, or
    /// `stem-2.ext`, `-3`, … if taken. Never replaces: if another run takes the name while
    /// this one runs, [`AtomicFile::commit`] moves on to the next free name, so N runs started at
    /// once give N files.
    pub fn create_unused(dir: &Path, stem: &str, ext: &str) -> Result<Self, OutputError> {
        remove_stale_temporaries(dir);
        let mut taken = 0;
        loop {
            let p = unused_path_after(dir, stem, ext, taken);
            match Self::create(&p, false) {
                Ok(mut f) => {
                    f.default_name = Some((dir.to_path_buf(), stem.to_string(), ext.to_string()));
                    return Ok(f);
                }
                // Taken or reserved meanwhile by another run: the next name.
                Err(e)
                    if matches!(
                        e.error.kind(),
                        io::ErrorKind::AlreadyExists | io::ErrorKind::ResourceBusy
                    ) && taken < 10_000 =>
                {
                    taken = name_index(&p, stem, ext);
                }
                Err(e) => return Err(e),
            }
        }
    }

    /// The target path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The temporary file's path (for tests and messages); `None` when writing through.
    pub fn temporary(&self) -> Option<&Path> {
        self.tmp.as_deref()
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut Sink {
        self.writer.as_mut().expect("present until commit")
    }

    /// Flushes, syncs and moves the file into place. Without `force`, an existing target
    /// (created meanwhile by someone else) is kept and this fails.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let target = self.target.clone();
        let err = |error| OutputError {
            path: target.clone(),
            error,
        };
        let file = match self.writer.take().expect("present until commit") {
            Sink::File(w) => match w.into_inner() {
                Ok(f) => f,
                Err(e) => {
                    // The last buffered bytes did not fit (a full disk): no temporary stays.
                    if let Some(tmp) = &self.tmp {
                        let _ = std::fs::remove_file(tmp);
                    }
                    return Err(err(e.into_error()));
                }
            },
            Sink::Stream(mut w) => {
                // Written through to a device or FIFO: nothing to move.
                w.flush().map_err(err)?;
                return Ok(self.target.clone());
            }
        };
        let Some(tmp) = self.tmp.clone() else {
            return Ok(self.target.clone());
        };
        if let Err(e) = file.sync_all() {
            drop(file);
            let _ = std::fs::remove_file(&tmp);
            return Err(err(e));
        }
        drop(file);
        // The target must still be what it was checked to be (nothing, or with `force` a
        // regular file): never replace a device, link or folder that appeared meanwhile.
        let now = existing(&self.target);
        if !matches!(now, Existing::Nothing | Existing::RegularFile) {
            let _ = std::fs::remove_file(&tmp);
            let why = match now {
                Existing::Refused(why) => why,
                _ => "is no longer a regular file; not replaced",
            };
            return Err(err(io::Error::new(io::ErrorKind::InvalidInput, why)));
        }
        let mut kept = Vec::new();
        loop {
            match self.place(&tmp) {
                Ok(()) => return Ok(self.target.clone()),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    if let Some((dir, stem, ext)) = &self.default_name {
                        // Another run placed a file under this name first: the next one free
                        // and not reserved by a run still going.
                        let mut taken = name_index(&self.target, stem, ext);
                        loop {
                            let next = unused_path_after(dir, stem, ext, taken);
                            let name = next.file_name().map(|n| n.to_string_lossy().into_owned());
                            match Reservation::take(dir, &name.unwrap_or_default()) {
                                Ok(r) => {
                                    // The old name's reservation stays held until the temporary
                                    // (named after it) is placed, or a cleaner could take it for
                                    // a dead writer's.
                                    kept.extend(self.reservation.replace(r));
                                    self.target = next;
                                    break;
                                }
                                Err(_) if taken < 10_000 => taken = name_index(&next, stem, ext),
                                Err(e) => {
                                    let _ = std::fs::remove_file(&tmp);
                                    return Err(OutputError {
                                        path: next,
                                        error: e,
                                    });
                                }
                            }
                        }
                        continue;
                    }
                    let _ = std::fs::remove_file(&tmp);
                    return Err(OutputError {
                        path: self.target.clone(),
                        error: e,
                    });
                }
                Err(e) => {
                    let _ = std::fs::remove_file(&tmp);
                    return Err(OutputError {
                        path: self.target.clone(),
                        error: e,
                    });
                }
            }
        }
    }

    fn place(&self, tmp: &Path) -> io::Result<()> {
        if self.force {
            std::fs::rename(tmp, &self.target)
        } else {
            // A hard link fails if the target exists: no window in which it could be clobbered.
            match std::fs::hard_link(tmp, &self.target) {
                Ok(()) => {
                    let _ = std::fs::remove_file(tmp);
                    Ok(())
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => Err(e),
                // File systems without hard links: check, then rename.
                Err(_) if self.target.symlink_metadata().is_err() => {
                    std::fs::rename(tmp, &self.target)
                }
                Err(e) => Err(e),
            }
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Not committed (error, cancel or panic): nothing half-written stays behind.
        if self.writer.take().is_some()
            && let Some(tmp) = &self.tmp
        {
            let _ = std::fs::remove_file(tmp);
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

/// The index of a default name: 1 for `stem.ext`, i for `stem-i.ext`.
fn name_index(p: &Path, stem: &str, ext: &str) -> u32 {
    let name = p
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    name.strip_prefix(stem)
        .and_then(|r| r.strip_suffix(&format!(".{ext}")))
        .and_then(|r| {
            if r.is_empty() {
                Some(1)
            } else {
                r.strip_prefix('-')?.parse().ok()
            }
        })
        .unwrap_or(1)
}

/// The first default name after index `after` (0: from the start) that is neither taken nor
/// reserved by a run still going.
fn unused_path_after(dir: &Path, stem: &str, ext: &str, after: u32) -> PathBuf {
    (after + 1..)
        .map(|i| {
            if i == 1 {
                dir.join(format!("{stem}.{ext}"))
            } else {
                dir.join(format!("{stem}-{i}.{ext}"))
            }
        })
        .find(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            p.symlink_metadata().is_err() && !held(&lock_path(dir, &name))
        })
        .unwrap_or_else(|| dir.join(format!("{stem}.{ext}")))
}
