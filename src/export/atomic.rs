//! Outputs that land whole or not at all: a temporary beside the final name, renamed into
//! place at the end without replacing what appeared meanwhile; stale temporaries of dead
//! processes removed.

use std::fs::{self, File};
use std::path::{Path, PathBuf};

use super::io;
use crate::Error;

/// The folder a temporary for `path` goes in and its name's start, `.NAME.ikchain-PID.`;
/// stale temporaries of dead processes in that folder are removed on the way.
fn temp_parts(path: &Path) -> Result<(PathBuf, String), Error> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::Input(format!("{}: not a file name", path.display())))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        let why = if parent.exists() {
            "is not a folder"
        } else {
            "does not exist"
        };
        return Err(Error::Input(format!(
            "{}: the folder {} {why}",
            path.display(),
            parent.display()
        )));
    }
    remove_stale_temporaries(&parent);
    let prefix = format!(
        ".{}.ikchain-{}.",
        name.to_string_lossy(),
        std::process::id()
    );
    Ok((parent, prefix))
}

/// The process id in a temporary's name, `.NAME.ikchain-PID.tmp` (a folder of frames) or
/// `.NAME.ikchain-PID.XXXXXX.tmp` (a file), if it is one.
fn temp_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (_, owner) = rest.rsplit_once(".ikchain-")?;
    let pid = owner.split_once('.').map_or(owner, |(pid, _)| pid);
    pid.parse().ok()
}

/// Removes `.NAME.ikchain-PID.tmp` files and folders in `dir` whose process is gone. Only
/// where the system says which processes live (`/proc`); elsewhere they stay, named so that a
/// user recognises them.
fn remove_stale_temporaries(dir: &Path) {
    let proc = Path::new("/proc/self");
    if !proc.exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = temp_owner(&name.to_string_lossy()) else {
            continue;
        };
        if pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        let p = entry.path();
        let _ = if p.is_dir() {
            fs::remove_dir_all(&p)
        } else {
            fs::remove_file(&p)
        };
    }
}

/// Checks that an existing `path` may be replaced with `force`: only a regular file (a device
/// such as `/dev/full`, a FIFO or a socket is never replaced).
fn replaceable(path: &Path, force: bool) -> Result<(), Error> {
    let Ok(meta) = fs::metadata(path) else {
        return Ok(());
    };
    if meta.is_dir() {
        return Err(Error::Input(format!(
            "{} is a folder; give a file name",
            path.display()
        )));
    }
    if !meta.is_file() {
        return Err(Error::Input(format!(
            "{} is not a regular file (a device, FIFO or socket); ikchain never replaces one",
            path.display()
        )));
    }
    if !force {
        return Err(Error::Exists(path.to_path_buf()));
    }
    Ok(())
}

/// Renames `from` to `to`, failing if `to` exists (atomically where the system can: Linux's
/// `renameat2(RENAME_NOREPLACE)`; for a file elsewhere, a hard link and an unlink).
fn rename_noreplace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(any(target_os = "linux", target_os = "android"))]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        match renameat_with(CWD, from, CWD, to, RenameFlags::NOREPLACE) {
            Ok(()) => return Ok(()),
            Err(e) if e == rustix::io::Errno::EXIST => {
                return Err(std::io::Error::from(std::io::ErrorKind::AlreadyExists));
            }
            // A file system without the flag: fall through to the portable way.
            Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
            Err(e) => return Err(e.into()),
        }
    }
    if from.is_dir() {
        if to.symlink_metadata().is_ok() {
            return Err(std::io::Error::from(std::io::ErrorKind::AlreadyExists));
        }
        return fs::rename(from, to);
    }
    fs::hard_link(from, to)?;
    fs::remove_file(from)
}

/// Moves a finished temporary to `to`, which must not exist: one that appeared while
/// rendering is kept and reported.
fn place_new(from: &Path, to: &Path) -> Result<(), Error> {
    rename_noreplace(from, to).map_err(|e| {
        if e.kind() == std::io::ErrorKind::AlreadyExists {
            Error::Appeared(to.to_path_buf())
        } else {
            io(to)(e)
        }
    })
}

/// The temporaries being written now (files and folders), for [`remove_live_temporaries`].
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// One entry of [`LIVE`], removed from it when dropped (committed or abandoned).
#[derive(Debug)]
struct Live(PathBuf);

impl Live {
    fn new(path: &Path) -> Self {
        if let Ok(mut l) = LIVE.lock() {
            l.push(path.to_path_buf());
        }
        Live(path.to_path_buf())
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Ok(mut l) = LIVE.lock()
            && let Some(i) = l.iter().position(|p| *p == self.0)
        {
            l.swap_remove(i);
        }
    }
}

/// Removes every temporary being written now: for a process about to exit on a signal, whose
/// main thread is inside a long solve and cannot unwind in time. Returns how many it removed.
pub fn remove_live_temporaries() -> usize {
    let Ok(list) = LIVE.lock() else { return 0 };
    list.iter()
        .filter(|p| {
            if p.is_dir() {
                fs::remove_dir_all(p).is_ok()
            } else {
                fs::remove_file(p).is_ok()
            }
        })
        .count()
}

/// A file written under a temporary name beside `path` (tempfile's `NamedTempFile`, named
/// `.NAME.ikchain-PID.XXXXXX.tmp`) and moved over it on `commit`. Dropped without commit, the
/// temporary is removed.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    temp: tempfile::NamedTempFile,
    force: bool,
    _live: Live,
}

impl AtomicFile {
    /// Checks that `path` may be written (absent, or a regular file with `force`) and creates
    /// the temporary file.
    pub fn create(path: &Path, force: bool) -> Result<(Self, File), Error> {
        replaceable(path, force)?;
        let (dir, prefix) = temp_parts(path)?;
        let cannot = |e: std::io::Error| Error::Io {
            path: path.to_path_buf(),
            error: std::io::Error::new(e.kind(), format!("cannot write here: {e}")),
        };
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp").rand_bytes(6);
        // An output is an ordinary file: the mode a plain `File::create` gives (0666 less the
        // umask), not a temporary's private 0600.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let temp = builder.tempfile_in(&dir).map_err(cannot)?;
        let file = temp.reopen().map_err(cannot)?;
        Ok((
            Self {
                path: path.to_path_buf(),
                _live: Live::new(temp.path()),
                temp,
                force,
            },
            file,
        ))
    }

    /// The temporary path (for writers that open it themselves, like ffmpeg).
    pub fn temp_path(&self) -> &Path {
        self.temp.path()
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Moves the temporary to the final path. Without `force` nothing is replaced, not even
    /// a file that appeared there while this one was written (`persist_noclobber`); with it,
    /// only a regular file.
    pub fn commit(self) -> Result<(), Error> {
        let result = if self.force {
            replaceable(&self.path, true)?;
            self.temp.persist(&self.path)
        } else {
            self.temp.persist_noclobber(&self.path)
        };
        result.map(|_| ()).map_err(|e| {
            if e.error.kind() == std::io::ErrorKind::AlreadyExists {
                Error::Appeared(self.path.clone())
            } else {
                io(&self.path)(e.error)
            }
        })
    }
}

/// A folder of frames written beside `path` and moved into place on `commit`.
#[derive(Debug)]
pub(super) struct AtomicDir {
    path: PathBuf,
    /// Removed when dropped uncommitted.
    temp: tempfile::TempDir,
    /// The folder was there at the start (so `force` was given, or it was empty).
    existed: bool,
    _live: Live,
}

fn is_frame_name(name: &str) -> bool {
    name.len() == "frame_00000.png".len()
        && name.starts_with("frame_")
        && name.ends_with(".png")
        && name[6..11].bytes().all(|b| b.is_ascii_digit())
}

impl AtomicDir {
    pub(super) fn create(path: &Path, force: bool) -> Result<Self, Error> {
        if path.exists() {
            if !path.is_dir() {
                let what = if path.is_file() {
                    "a file"
                } else {
                    "not a folder (a device, FIFO or socket)"
                };
                return Err(Error::Input(format!(
                    "{} is {what}; a PNG sequence needs a folder (or name a .gif, .png, .mp4 or .webm)",
                    path.display()
                )));
            }
            let non_empty = fs::read_dir(path).map_err(io(path))?.next().is_some();
            if non_empty && !force {
                return Err(Error::NotEmpty(path.to_path_buf()));
            }
        }
        let (dir, prefix) = temp_parts(path)?;
        let temp = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(".tmp")
            .rand_bytes(6)
            .tempdir_in(&dir)
            .map_err(|e| Error::Io {
                path: path.to_path_buf(),
                error: std::io::Error::new(e.kind(), format!("cannot write here: {e}")),
            })?;
        Ok(Self {
            existed: path.exists(),
            path: path.to_path_buf(),
            _live: Live::new(temp.path()),
            temp,
        })
    }

    /// The temporary folder the frames are written into.
    pub(super) fn temp_path(&self) -> &Path {
        self.temp.path()
    }

    /// Moves the frames in. An existing folder keeps its other files; its old frames beyond
    /// the new count are removed so the sequence is exactly the new one.
    pub(super) fn commit(self) -> Result<(), Error> {
        let temp = self.temp.path();
        if !self.existed {
            // Nothing was there: nothing may be replaced now either.
            place_new(temp, &self.path)?;
            // Moved: nothing is left to remove.
            let _ = self.temp.keep();
        } else {
            let mut new = std::collections::HashSet::new();
            for entry in fs::read_dir(temp).map_err(io(temp))? {
                let entry = entry.map_err(io(temp))?;
                let name = entry.file_name();
                fs::rename(entry.path(), self.path.join(&name)).map_err(io(&self.path))?;
                new.insert(name);
            }
            for entry in fs::read_dir(&self.path).map_err(io(&self.path))? {
                let entry = entry.map_err(io(&self.path))?;
                let name = entry.file_name();
                if is_frame_name(&name.to_string_lossy()) && !new.contains(&name) {
                    fs::remove_file(entry.path()).map_err(io(&self.path))?;
                }
            }
        }
        Ok(())
    }
}

pub(super) fn sync(path: &Path) -> Result<(), Error> {
    File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(io(path))
}

/// Whether `path` is the file this process's standard output goes to (`ikchain solve >
/// out.jsonl --iterations out.jsonl` would interleave two outputs in one file).
pub fn is_stdout(path: &Path) -> bool {
    // Never opened unless a regular file: opening a FIFO blocks until a writer comes.
    if !fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return false;
    }
    match (
        same_file::Handle::stdout(),
        same_file::Handle::from_path(path),
    ) {
        (Ok(out), Ok(p)) => out == p,
        _ => false,
    }
}

/// Whether two paths name the same file: the same file when both exist (`same-file`), else
/// the same absolute path (the folder resolved, the file name compared as given).
pub fn same_file(a: &Path, b: &Path) -> bool {
    // Only regular files and folders are opened to compare them: opening a FIFO blocks.
    let openable = |p: &Path| fs::metadata(p).is_ok_and(|m| m.is_file() || m.is_dir());
    if openable(a)
        && openable(b)
        && let Ok(same) = same_file::is_same_file(a, b)
    {
        return same;
    }
    let absolute = |p: &Path| -> Option<PathBuf> {
        let parent = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(fs::canonicalize(parent).ok()?.join(p.file_name()?))
    };
    match (absolute(a), absolute(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// An output written in full under its temporary name, waiting to be moved into place.
pub(super) enum Pending {
    File(AtomicFile),
    Dir(AtomicDir),
}

impl Pending {
    pub(super) fn commit(self) -> Result<(), Error> {
        match self {
            Pending::File(f) => f.commit(),
            Pending::Dir(d) => d.commit(),
        }
    }
}
