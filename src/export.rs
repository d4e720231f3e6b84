//! Headless replay of a script into frames, and the frame sinks: a PNG sequence (encoded in
//! parallel), a GIF (palette from the first frame, frames mapped and LZW-compressed in parallel),
//! an APNG, and MP4/WebM through a pipe into the system `ffmpeg`.
//!
//! Nothing is lost: every output is written to a temporary file or folder beside the final one
//! and renamed at the end, an existing file or a non-empty folder is only replaced with `force`,
//! and an error halfway leaves no half file under the final name. Memory is bounded: a fixed
//! pool of frame buffers circulates between the renderer and the encoders.

use std::collections::BTreeMap;
use std::fmt;
use std::fs::{self, File};
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, SyncSender, channel, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tiny_skia::PixmapMut;

use crate::render::Renderer;
use crate::scene::Scene;
use crate::script::Script;

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// A folder of `frame_00000.png`, ...
    Png,
    /// An animated GIF.
    Gif,
    /// An animated PNG (a plain PNG when there is one frame).
    Apng,
    /// H.264 in MP4, through ffmpeg.
    Mp4,
    /// VP9 in WebM, through ffmpeg.
    Webm,
}

impl Format {
    /// The name users type.
    pub fn name(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Gif => "gif",
            Format::Apng => "apng",
            Format::Mp4 => "mp4",
            Format::Webm => "webm",
        }
    }

    /// The format an output path implies: `.gif`, `.png`/`.apng` (a file), `.mp4`, `.webm`;
    /// anything else is a folder of PNG frames.
    pub fn from_path(path: &Path) -> Format {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("gif") => Format::Gif,
            Some("png") | Some("apng") => Format::Apng,
            Some("mp4") => Format::Mp4,
            Some("webm") => Format::Webm,
            _ => Format::Png,
        }
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "png" => Format::Png,
            "gif" => Format::Gif,
            "apng" => Format::Apng,
            "mp4" => Format::Mp4,
            "webm" => Format::Webm,
            _ => {
                return Err(format!(
                    "unknown format {s:?} (expected png, gif, apng, mp4 or webm)"
                ));
            }
        })
    }
}

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The options or the script cannot be rendered as asked (bad input).
    #[error("{0}")]
    Input(String),
    /// Reading or writing a file failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
    /// A file or folder appeared under the output's name while it was being written; it was
    /// left as it is.
    #[error("{} appeared while rendering; it was not replaced (use --force to overwrite)", .0.display())]
    Appeared(PathBuf),
    /// Ctrl-C or SIGTERM arrived; the temporaries were removed and nothing was written.
    #[error("interrupted; nothing was written")]
    Interrupted,
    /// An encoder failed.
    #[error("{0}")]
    Encode(String),
    /// ffmpeg is not installed.
    #[error(
        "ffmpeg was not found on PATH; install it (Debian/Ubuntu: `apt-get install ffmpeg`, macOS: `brew install ffmpeg`) or render to .gif or .apng instead"
    )]
    FfmpegMissing,
    /// ffmpeg ran and failed.
    #[error("ffmpeg failed ({status}):\n{stderr}")]
    Ffmpeg {
        /// Its exit status.
        status: String,
        /// What it printed.
        stderr: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |error| ExportError::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// Set by [`interrupt`]: a render in progress stops at the next frame, removes its
/// temporaries and returns [`ExportError::Interrupted`].
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Asks a running render to stop (the binary calls this on Ctrl-C and SIGTERM).
pub fn interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

fn check_interrupt() -> Result<(), ExportError> {
    if INTERRUPTED.load(Ordering::SeqCst) {
        Err(ExportError::Interrupted)
    } else {
        Ok(())
    }
}

/// How to render.
#[derive(Debug, Clone)]
pub struct RenderOptions {
    /// The final output path.
    pub output: PathBuf,
    /// The format (default: from the output's extension).
    pub format: Option<Format>,
    /// Output size (default: the canvas). The scene is scaled to fit, centred.
    pub size: Option<(u32, u32)>,
    /// Frames per second (default: the canvas's).
    pub fps: Option<f64>,
    /// Only frames `a..b` (the solves still run from frame 0).
    pub frames: Option<(u64, u64)>,
    /// Write a CSV row per rendered frame here.
    pub trace: Option<PathBuf>,
    /// Draw the HUD and the plot.
    pub hud: bool,
    /// Replace an existing output.
    pub force: bool,
}

/// What a render did.
#[derive(Debug, Clone)]
pub struct RenderSummary {
    /// Frames written.
    pub frames: u64,
    /// Wall time, seconds.
    pub seconds: f64,
    /// The format written.
    pub format: Format,
    /// Output size.
    pub size: (u32, u32),
}

impl fmt::Display for RenderSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} frames {}x{} {} in {:.2} s ({:.0} frames/s)",
            self.frames,
            self.size.0,
            self.size.1,
            self.format.name(),
            self.seconds,
            self.frames as f64 / self.seconds.max(1e-9)
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Atomic outputs.

/// The temporary beside `path`: `.NAME.ikchain-PID.tmp` in the same folder (so the final
/// rename stays on one file system). Stale temporaries that dead processes left in that folder
/// (after a SIGKILL or a power cut) are removed on the way.
fn temp_name(path: &Path) -> Result<PathBuf, ExportError> {
    let name = path
        .file_name()
        .ok_or_else(|| ExportError::Input(format!("{}: not a file name", path.display())))?;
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
        return Err(ExportError::Input(format!(
            "{}: the folder {} {why}",
            path.display(),
            parent.display()
        )));
    }
    remove_stale_temporaries(&parent);
    Ok(parent.join(format!(
        ".{}.ikchain-{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// The process id in a temporary's name `.NAME.ikchain-PID.tmp`, if it is one.
fn temp_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (_, pid) = rest.rsplit_once(".ikchain-")?;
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
fn replaceable(path: &Path, force: bool) -> Result<(), ExportError> {
    let Ok(meta) = fs::metadata(path) else {
        return Ok(());
    };
    if meta.is_dir() {
        return Err(ExportError::Input(format!(
            "{} is a folder; give a file name",
            path.display()
        )));
    }
    if !meta.is_file() {
        return Err(ExportError::Input(format!(
            "{} is not a regular file (a device, FIFO or socket); ikchain never replaces one",
            path.display()
        )));
    }
    if !force {
        return Err(ExportError::Input(format!(
            "{} exists; use --force to overwrite it",
            path.display()
        )));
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
fn place_new(from: &Path, to: &Path) -> Result<(), ExportError> {
    rename_noreplace(from, to).map_err(|e| {
        if e.kind() == std::io::ErrorKind::AlreadyExists {
            ExportError::Appeared(to.to_path_buf())
        } else {
            io(to)(e)
        }
    })
}

/// A file written under a temporary name beside `path` and renamed over it on `commit`.
/// Dropped without commit, the temporary is removed.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    temp: PathBuf,
    force: bool,
    committed: bool,
}

impl AtomicFile {
    /// Checks that `path` may be written (absent, or a regular file with `force`) and creates
    /// the temporary file.
    pub fn create(path: &Path, force: bool) -> Result<(Self, File), ExportError> {
        replaceable(path, force)?;
        let temp = temp_name(path)?;
        let file = File::create(&temp).map_err(|e| ExportError::Io {
            path: path.to_path_buf(),
            error: std::io::Error::new(e.kind(), format!("cannot write here: {e}")),
        })?;
        Ok((
            Self {
                path: path.to_path_buf(),
                temp,
                force,
                committed: false,
            },
            file,
        ))
    }

    /// The temporary path (for writers that open it themselves, like ffmpeg).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Moves the temporary to the final path. Without `force` nothing is replaced, not even
    /// a file that appeared there while this one was written; with it, only a regular file.
    pub fn commit(mut self) -> Result<(), ExportError> {
        if self.force {
            replaceable(&self.path, true)?;
            fs::rename(&self.temp, &self.path).map_err(io(&self.path))?;
        } else {
            place_new(&self.temp, &self.path)?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_file(&self.temp);
        }
    }
}

/// A folder of frames written beside `path` and moved into place on `commit`.
#[derive(Debug)]
struct AtomicDir {
    path: PathBuf,
    temp: PathBuf,
    /// The folder was there at the start (so `force` was given, or it was empty).
    existed: bool,
    committed: bool,
}

fn is_frame_name(name: &str) -> bool {
    name.len() == "frame_00000.png".len()
        && name.starts_with("frame_")
        && name.ends_with(".png")
        && name[6..11].bytes().all(|b| b.is_ascii_digit())
}

impl AtomicDir {
    fn create(path: &Path, force: bool) -> Result<Self, ExportError> {
        if path.exists() {
            if !path.is_dir() {
                let what = if path.is_file() {
                    "a file"
                } else {
                    "not a folder (a device, FIFO or socket)"
                };
                return Err(ExportError::Input(format!(
                    "{} is {what}; a PNG sequence needs a folder (or name a .gif, .png, .mp4 or .webm)",
                    path.display()
                )));
            }
            let non_empty = fs::read_dir(path).map_err(io(path))?.next().is_some();
            if non_empty && !force {
                return Err(ExportError::Input(format!(
                    "{} is not empty; use --force to write frames into it",
                    path.display()
                )));
            }
        }
        let temp = temp_name(path)?;
        fs::create_dir(&temp).map_err(|e| ExportError::Io {
            path: path.to_path_buf(),
            error: std::io::Error::new(e.kind(), format!("cannot write here: {e}")),
        })?;
        Ok(Self {
            existed: path.exists(),
            path: path.to_path_buf(),
            temp,
            committed: false,
        })
    }

    /// Moves the frames in. An existing folder keeps its other files; its old frames beyond
    /// the new count are removed so the sequence is exactly the new one.
    fn commit(mut self) -> Result<(), ExportError> {
        if !self.existed {
            // Nothing was there: nothing may be replaced now either.
            place_new(&self.temp, &self.path)?;
        } else {
            let mut new = std::collections::HashSet::new();
            for entry in fs::read_dir(&self.temp).map_err(io(&self.temp))? {
                let entry = entry.map_err(io(&self.temp))?;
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
            let _ = fs::remove_dir(&self.temp);
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for AtomicDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.temp);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// A bounded pool of frame buffers and the encoder threads they go to.

type Job = (u64, Vec<u8>);

struct Workers {
    tx: Option<SyncSender<Job>>,
    free: Receiver<Vec<u8>>,
    free_tx: Sender<Vec<u8>>,
    handles: Vec<JoinHandle<Result<(), ExportError>>>,
    made: usize,
    max: usize,
    len: usize,
    failed: Arc<AtomicBool>,
}

impl Workers {
    /// `n` threads each running `work(index, rgba)` on frames of `len` bytes; at most
    /// `max_buffers` frames exist at once.
    fn spawn<F>(n: usize, len: usize, max_buffers: usize, work: F) -> Self
    where
        F: Fn(u64, &[u8]) -> Result<(), ExportError> + Send + Sync + 'static,
    {
        let (tx, rx) = sync_channel::<Job>(max_buffers);
        let rx = Arc::new(Mutex::new(rx));
        let (free_tx, free) = channel();
        let work = Arc::new(work);
        let failed = Arc::new(AtomicBool::new(false));
        let handles = (0..n)
            .map(|_| {
                let rx = Arc::clone(&rx);
                let free_tx = free_tx.clone();
                let work = Arc::clone(&work);
                let failed = Arc::clone(&failed);
                std::thread::spawn(move || {
                    loop {
                        let job = rx.lock().map_err(|_| {
                            ExportError::Encode("an encoder thread panicked".into())
                        })?;
                        let Ok((k, buf)) = job.recv() else {
                            return Ok(());
                        };
                        drop(job);
                        if let Err(e) = work(k, &buf) {
                            failed.store(true, Ordering::SeqCst);
                            return Err(e);
                        }
                        let _ = free_tx.send(buf);
                    }
                })
            })
            .collect();
        Self {
            tx: Some(tx),
            free,
            free_tx,
            handles,
            made: 0,
            max: max_buffers,
            len,
            failed,
        }
    }

    /// A buffer to render into: a returned one, a new one while under the cap, or wait.
    fn buffer(&mut self) -> Result<Vec<u8>, ExportError> {
        if let Ok(b) = self.free.try_recv() {
            return Ok(b);
        }
        if self.made < self.max {
            self.made += 1;
            return Ok(vec![0; self.len]);
        }
        loop {
            check_interrupt()?;
            match self.free.recv_timeout(Duration::from_millis(50)) {
                Ok(b) => return Ok(b),
                Err(RecvTimeoutError::Timeout) if !self.failed.load(Ordering::SeqCst) => {}
                Err(_) => {
                    return Err(self
                        .join()
                        .err()
                        .unwrap_or_else(|| ExportError::Encode("the encoders stopped".into())));
                }
            }
        }
    }

    fn send(&mut self, k: u64, buf: Vec<u8>) -> Result<(), ExportError> {
        if self.failed.load(Ordering::SeqCst) {
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| ExportError::Encode("the encoders stopped".into())));
        }
        let tx = self.tx.as_ref().expect("not finished");
        if tx.send((k, buf)).is_err() {
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| ExportError::Encode("the encoders stopped".into())));
        }
        Ok(())
    }

    /// Waits for every frame to be encoded; the first error wins.
    fn join(&mut self) -> Result<(), ExportError> {
        self.tx = None;
        let _ = &self.free_tx;
        let mut result = Ok(());
        for h in self.handles.drain(..) {
            let r = h
                .join()
                .unwrap_or_else(|_| Err(ExportError::Encode("an encoder thread panicked".into())));
            if result.is_ok() {
                result = r;
            }
        }
        result
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        let _ = self.join();
    }
}

// ---------------------------------------------------------------------------------------------
// Sinks.

enum Sink {
    // Fields drop in order: the workers stop before the temporary output is removed.
    Png {
        workers: Workers,
        dir: AtomicDir,
        /// Frame number of the first frame written (files carry their frame numbers).
        first: u64,
    },
    Gif {
        workers: Workers,
        writer: Option<JoinHandle<Result<(), ExportError>>>,
        file: AtomicFile,
        frames_tx: Option<Sender<(u64, gif::Frame<'static>)>>,
        palette: Option<Arc<Palette>>,
        size: (u32, u32),
        delay: u16,
        threads: usize,
        pending_writer: Option<(File, u64)>,
    },
    Apng {
        file: AtomicFile,
        /// Unbuffered: png's writer would drop a buffer's last flush, and its error with it.
        writer: png::Writer<File>,
    },
    Ffmpeg {
        /// One thread writes frames into ffmpeg's stdin while the next frame renders.
        workers: Workers,
        proc: Ffmpeg,
        file: AtomicFile,
    },
}

/// How long ffmpeg may make no progress (accept no bytes of a frame waiting for it while its
/// output does not grow, or not exit after the last frame) before it is stopped.
pub const FFMPEG_STALL: Duration = Duration::from_secs(5);

/// What the watchdog and the writer share about a running ffmpeg.
#[derive(Debug)]
struct Watch {
    start: Instant,
    /// Milliseconds after `start` of the last progress.
    last: AtomicU64,
    /// Something waits on ffmpeg: a frame being written, or its exit after the last one.
    waiting: AtomicBool,
    /// The watchdog stopped ffmpeg because it made no progress.
    stalled: AtomicBool,
    /// The render is over; the watchdog ends.
    stop: AtomicBool,
}

impl Watch {
    fn progress(&self) {
        self.last
            .store(self.start.elapsed().as_millis() as u64, Ordering::SeqCst);
    }

    fn idle_for(&self) -> Duration {
        let now = self.start.elapsed().as_millis() as u64;
        Duration::from_millis(now.saturating_sub(self.last.load(Ordering::SeqCst)))
    }
}

/// A running ffmpeg fed raw frames on stdin; its stderr is drained on a thread, and a
/// watchdog stops it when it makes no progress for [`FFMPEG_STALL`] or the render is
/// interrupted. Dropped before `finish`, it is killed.
struct Ffmpeg {
    child: Arc<Mutex<Child>>,
    stderr: Option<Receiver<String>>,
    watch: Arc<Watch>,
    watchdog: Option<JoinHandle<()>>,
    done: bool,
}

impl Ffmpeg {
    fn start(mut child: Child, output: PathBuf) -> (Self, std::process::ChildStdin) {
        let stdin = child.stdin.take().expect("piped");
        // Drain stderr on its own thread so ffmpeg never blocks on a full pipe.
        let mut err = child.stderr.take().expect("piped");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = err.read_to_string(&mut s);
            let _ = tx.send(s);
        });
        let child = Arc::new(Mutex::new(child));
        let watch = Arc::new(Watch {
            start: Instant::now(),
            last: AtomicU64::new(0),
            waiting: AtomicBool::new(false),
            stalled: AtomicBool::new(false),
            stop: AtomicBool::new(false),
        });
        let watchdog = {
            let (child, watch) = (Arc::clone(&child), Arc::clone(&watch));
            std::thread::spawn(move || {
                let mut size = 0;
                while !watch.stop.load(Ordering::SeqCst) {
                    std::thread::sleep(Duration::from_millis(20));
                    // A growing output is progress too (ffmpeg encoding what it has).
                    let now = fs::metadata(&output).map_or(0, |m| m.len());
                    if now != size {
                        size = now;
                        watch.progress();
                    }
                    let interrupted = INTERRUPTED.load(Ordering::SeqCst);
                    let stalled =
                        watch.waiting.load(Ordering::SeqCst) && watch.idle_for() > FFMPEG_STALL;
                    if interrupted || stalled {
                        watch.stalled.store(stalled, Ordering::SeqCst);
                        if let Ok(mut c) = child.lock() {
                            let _ = c.kill();
                        }
                        return;
                    }
                }
            })
        };
        (
            Self {
                child,
                stderr: Some(rx),
                watch,
                watchdog: Some(watchdog),
                done: false,
            },
            stdin,
        )
    }

    /// Waits for ffmpeg to exit (stdin is closed by now); the watchdog stops it after
    /// [`FFMPEG_STALL`] without progress. Its status and what it printed.
    fn wait(&mut self) -> (Option<std::process::ExitStatus>, String) {
        self.watch.progress();
        self.watch.waiting.store(true, Ordering::SeqCst);
        let status = loop {
            match self.child.lock().map(|mut c| c.try_wait()) {
                Ok(Ok(Some(status))) => break Some(status),
                Ok(Ok(None)) => std::thread::sleep(Duration::from_millis(5)),
                _ => break None,
            }
        };
        self.done = true;
        self.watch.stop.store(true, Ordering::SeqCst);
        if let Some(w) = self.watchdog.take() {
            let _ = w.join();
        }
        // A child of ffmpeg could hold its stderr open: do not wait for that for long.
        let text = self
            .stderr
            .take()
            .and_then(|rx| rx.recv_timeout(Duration::from_secs(2)).ok())
            .unwrap_or_default();
        (status, text.trim().to_string())
    }

    /// Why ffmpeg stopped: interrupted, stopped by the watchdog, or failed on its own.
    fn stopped(
        &self,
        status: Option<std::process::ExitStatus>,
        stderr: String,
        after_last_frame: bool,
    ) -> ExportError {
        if INTERRUPTED.load(Ordering::SeqCst) {
            return ExportError::Interrupted;
        }
        if self.watch.stalled.load(Ordering::SeqCst) {
            let what = if after_last_frame {
                "it did not exit after the last frame"
            } else {
                "it accepted no frame data"
            };
            let said = if stderr.is_empty() {
                String::new()
            } else {
                format!("; it said:\n{stderr}")
            };
            return ExportError::Encode(format!(
                "ffmpeg made no progress for {} s ({what}) and was stopped{said}",
                FFMPEG_STALL.as_secs()
            ));
        }
        ExportError::Ffmpeg {
            status: status.map(|s| s.to_string()).unwrap_or_default(),
            stderr,
        }
    }

    /// Why ffmpeg stopped taking frames (after the writer thread has closed stdin).
    fn failure(&mut self) -> ExportError {
        let (status, stderr) = self.wait();
        self.stopped(status, stderr, false)
    }

    /// After the last frame: ffmpeg must exit successfully and leave a non-empty file.
    fn finish(&mut self, output: &Path) -> Result<(), ExportError> {
        let (status, stderr) = self.wait();
        let ok = status.is_some_and(|s| s.success());
        if !ok || INTERRUPTED.load(Ordering::SeqCst) || self.watch.stalled.load(Ordering::SeqCst) {
            return Err(self.stopped(status, stderr, true));
        }
        match fs::metadata(output) {
            Ok(m) if m.len() > 0 => Ok(()),
            Ok(_) => Err(ExportError::Encode(
                "ffmpeg exited successfully but wrote an empty file".into(),
            )),
            Err(_) => Err(ExportError::Encode(
                "ffmpeg exited successfully but wrote no file".into(),
            )),
        }
    }
}

impl Drop for Ffmpeg {
    fn drop(&mut self) {
        self.watch.stop.store(true, Ordering::SeqCst);
        if !self.done
            && let Ok(mut c) = self.child.lock()
        {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Frame buffers in flight: two per encoder and one rendering, but no more than about 512 MiB
/// of them (a 16384x16384 frame is 1 GiB), and at least one.
fn pool_size(threads: usize, frame_bytes: usize) -> usize {
    (2 * threads + 1)
        .min((512 << 20) / frame_bytes.max(1))
        .max(1)
}

fn threads() -> usize {
    std::thread::available_parallelism().map_or(2, |n| n.get())
}

/// Writes one RGBA image as a PNG, atomically (a temporary beside it, renamed at the end);
/// an existing file is only replaced with `force`.
pub fn write_png(path: &Path, w: u32, h: u32, rgba: &[u8], force: bool) -> Result<(), ExportError> {
    let (file, f) = AtomicFile::create(path, force)?;
    drop(f);
    encode_png(file.temp_path(), w, h, rgba)?;
    file.commit()
}

fn encode_png(path: &Path, w: u32, h: u32, rgba: &[u8]) -> Result<(), ExportError> {
    let file = File::create(path).map_err(io(path))?;
    let mut enc = png::Encoder::new(BufWriter::with_capacity(1 << 16, file), w, h);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    // One filter for every row: Up turns our mostly flat frames into zeros for fdeflate, at a
    // fraction of the adaptive filter's cost.
    enc.set_filter(png::Filter::Up);
    let mut writer = enc
        .write_header()
        .map_err(|e| ExportError::Encode(format!("{}: {e}", path.display())))?;
    writer
        .write_image_data(rgba)
        .map_err(|e| ExportError::Encode(format!("{}: {e}", path.display())))?;
    writer
        .finish()
        .map_err(|e| ExportError::Encode(format!("{}: {e}", path.display())))
}

/// The GIF palette (from the first frame) and a lookup from colour to index.
struct Palette {
    quant: color_quant::NeuQuant,
    rgb: Vec<u8>,
}

impl Palette {
    fn from_frame(rgba: &[u8]) -> Self {
        // Sample factor 10 (1 is the slowest, 30 the fastest): one frame, once.
        let quant = color_quant::NeuQuant::new(10, 256, rgba);
        let rgb = quant.color_map_rgb();
        Self { quant, rgb }
    }

    /// Maps every pixel to its palette index through a small colour cache: rendered frames
    /// hold few distinct colours (the background, anti-aliased edges).
    fn map(&self, rgba: &[u8], out: &mut Vec<u8>) {
        const SLOTS: usize = 4096;
        let mut keys = vec![u32::MAX; SLOTS];
        let mut vals = vec![0u8; SLOTS];
        out.clear();
        out.reserve(rgba.len() / 4);
        for px in rgba.chunks_exact(4) {
            let key = u32::from_le_bytes([px[0], px[1], px[2], 0]);
            let slot = (key.wrapping_mul(0x9E37_79B1) >> 20) as usize & (SLOTS - 1);
            if keys[slot] == key {
                out.push(vals[slot]);
            } else {
                let idx = self.quant.index_of(&[px[0], px[1], px[2], 255]) as u8;
                keys[slot] = key;
                vals[slot] = idx;
                out.push(idx);
            }
        }
    }
}

impl Sink {
    fn open(
        format: Format,
        path: &Path,
        size: (u32, u32),
        fps: f64,
        (first, frames): (u64, u64),
        force: bool,
    ) -> Result<Sink, ExportError> {
        let (w, h) = size;
        let len = (w * h * 4) as usize;
        let n = threads();
        match format {
            Format::Png => {
                let dir = AtomicDir::create(path, force)?;
                let temp = dir.temp.clone();
                let workers = Workers::spawn(n, len, pool_size(n, len), move |k, rgba| {
                    encode_png(&temp.join(format!("frame_{k:05}.png")), w, h, rgba)
                });
                Ok(Sink::Png {
                    dir,
                    workers,
                    first,
                })
            }
            Format::Gif => {
                if w > u16::MAX as u32 || h > u16::MAX as u32 {
                    return Err(ExportError::Input(format!(
                        "GIF frames are at most 65535 pixels wide and high (got {w}x{h})"
                    )));
                }
                let (file, f) = AtomicFile::create(path, force)?;
                let delay = ((100.0 / fps).round() as u16).max(2);
                // Workers start once the first frame has given the palette.
                Ok(Sink::Gif {
                    file,
                    workers: Workers::spawn(0, len, 1, |_, _| Ok(())),
                    writer: None,
                    frames_tx: None,
                    palette: None,
                    size,
                    delay,
                    threads: n,
                    pending_writer: Some((f, frames)),
                })
            }
            Format::Apng => {
                let (file, f) = AtomicFile::create(path, force)?;
                let mut enc = png::Encoder::new(f, w, h);
                enc.set_color(png::ColorType::Rgba);
                enc.set_depth(png::BitDepth::Eight);
                enc.set_compression(png::Compression::Fast);
                enc.set_filter(png::Filter::Up);
                if frames > 1 {
                    let frames32 = u32::try_from(frames).map_err(|_| {
                        ExportError::Input(format!("too many frames for APNG: {frames}"))
                    })?;
                    let enc_err = |e: png::EncodingError| ExportError::Encode(format!("APNG: {e}"));
                    enc.set_animated(frames32, 0).map_err(enc_err)?;
                    let (num, den) = frame_delay(fps);
                    enc.set_frame_delay(num, den).map_err(enc_err)?;
                }
                let writer = enc
                    .write_header()
                    .map_err(|e| ExportError::Encode(format!("APNG: {e}")))?;
                Ok(Sink::Apng { file, writer })
            }
            Format::Mp4 | Format::Webm => {
                let (file, f) = AtomicFile::create(path, force)?;
                drop(f);
                let mut cmd = Command::new("ffmpeg");
                cmd.args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
                    // Frames arrive as planar 4:2:0 (BT.709, limited range), converted on our
                    // side: 2.7x less through the pipe, no single-threaded swscale in ffmpeg.
                    .args(["-f", "rawvideo", "-pix_fmt", "yuv420p"])
                    .args(["-color_range", "tv", "-colorspace", "bt709"])
                    .args(["-s", &format!("{w}x{h}"), "-r", &format!("{fps}")])
                    .args(["-i", "pipe:0"]);
                if format == Format::Mp4 {
                    cmd.args(["-c:v", "libx264", "-preset", "ultrafast", "-crf", "20"])
                        .args(["-pix_fmt", "yuv420p", "-f", "mp4"]);
                } else {
                    cmd.args([
                        "-c:v",
                        "libvpx-vp9",
                        "-deadline",
                        "realtime",
                        "-cpu-used",
                        "8",
                    ])
                    .args(["-row-mt", "1", "-b:v", "0", "-crf", "32"])
                    .args(["-pix_fmt", "yuv420p", "-f", "webm"]);
                }
                cmd.arg(file.temp_path())
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped());
                let child = match cmd.spawn() {
                    Ok(c) => c,
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                        return Err(ExportError::FfmpegMissing);
                    }
                    Err(e) => return Err(ExportError::Encode(format!("cannot start ffmpeg: {e}"))),
                };
                let (proc, stdin) = Ffmpeg::start(child, file.temp_path().to_path_buf());
                let watch = Arc::clone(&proc.watch);
                let stdin = Mutex::new((Some(stdin), Yuv::new(w, h)));
                let len = (w * h * 4) as usize;
                let workers = Workers::spawn(1, len, 3, move |_, rgba| {
                    let mut guard = stdin
                        .lock()
                        .map_err(|_| ExportError::Encode("ffmpeg writer panicked".into()))?;
                    let (pipe, yuv) = &mut *guard;
                    yuv.convert(rgba)?;
                    watch.progress();
                    watch.waiting.store(true, Ordering::SeqCst);
                    let ok = pipe
                        .as_mut()
                        .is_some_and(|s| yuv.write(s, || watch.progress()).is_ok());
                    watch.waiting.store(false, Ordering::SeqCst);
                    if !ok {
                        // Close the pipe so ffmpeg ends; the caller collects what it said.
                        *pipe = None;
                        return Err(ExportError::Encode("ffmpeg stopped reading".into()));
                    }
                    Ok(())
                });
                Ok(Sink::Ffmpeg {
                    file,
                    proc,
                    workers,
                })
            }
        }
    }

    fn buffer(&mut self, len: usize) -> Result<Vec<u8>, ExportError> {
        match self {
            Sink::Png { workers, .. } => workers.buffer(),
            Sink::Ffmpeg { workers, proc, .. } => workers.buffer().map_err(|_| proc.failure()),
            Sink::Gif {
                workers,
                palette,
                writer,
                frames_tx,
                ..
            } if palette.is_some() => workers
                .buffer()
                .map_err(|e| gif_writer_error(writer, frames_tx).unwrap_or(e)),
            _ => Ok(vec![0; len]),
        }
    }

    fn push(&mut self, k: u64, rgba: Vec<u8>) -> Result<Option<Vec<u8>>, ExportError> {
        match self {
            Sink::Png { workers, first, .. } => {
                workers.send(*first + k, rgba)?;
                Ok(None)
            }
            Sink::Gif {
                workers,
                writer,
                frames_tx,
                palette,
                size,
                delay,
                threads,
                pending_writer,
                ..
            } => {
                if palette.is_none() {
                    let pal = Arc::new(Palette::from_frame(&rgba));
                    let (f, total) = pending_writer.take().expect("first frame");
                    let (ftx, frx) = channel::<(u64, gif::Frame<'static>)>();
                    let (w, h) = (size.0 as u16, size.1 as u16);
                    let global = pal.rgb.clone();
                    *writer = Some(std::thread::spawn(move || {
                        gif_writer(f, w, h, &global, total, frx)
                    }));
                    let pal2 = Arc::clone(&pal);
                    let ftx2 = ftx.clone();
                    let d = *delay;
                    let len = rgba.len();
                    *workers =
                        Workers::spawn(*threads, len, pool_size(*threads, len), move |k, rgba| {
                            let mut idx = Vec::new();
                            pal2.map(rgba, &mut idx);
                            let mut frame = gif::Frame::from_indexed_pixels(w, h, idx, None);
                            frame.delay = d;
                            frame.make_lzw_pre_encoded();
                            ftx2.send((k, frame))
                                .map_err(|_| ExportError::Encode("the GIF writer stopped".into()))
                        });
                    *frames_tx = Some(ftx);
                    *palette = Some(pal);
                }
                if let Err(e) = workers.send(k, rgba) {
                    return Err(gif_writer_error(writer, frames_tx).unwrap_or(e));
                }
                Ok(None)
            }
            Sink::Apng { writer, .. } => {
                writer
                    .write_image_data(&rgba)
                    .map_err(|e| ExportError::Encode(format!("APNG frame {k}: {e}")))?;
                Ok(Some(rgba))
            }
            Sink::Ffmpeg { proc, workers, .. } => {
                if workers.send(k, rgba).is_err() {
                    workers.join().ok();
                    return Err(proc.failure());
                }
                Ok(None)
            }
        }
    }

    /// Writes out everything, leaving the output under its temporary name.
    fn finish(self) -> Result<Pending, ExportError> {
        match self {
            Sink::Png {
                dir, mut workers, ..
            } => {
                workers.join()?;
                Ok(Pending::Dir(dir))
            }
            Sink::Gif {
                file,
                mut workers,
                mut writer,
                mut frames_tx,
                ..
            } => {
                if let Err(e) = workers.join() {
                    return Err(gif_writer_error(&mut writer, &mut frames_tx).unwrap_or(e));
                }
                drop(workers);
                if let Some(e) = gif_writer_error(&mut writer, &mut frames_tx) {
                    return Err(e);
                }
                sync(file.temp_path())?;
                Ok(Pending::File(file))
            }
            Sink::Apng { file, writer } => {
                writer
                    .finish()
                    .map_err(|e| ExportError::Encode(format!("APNG: {e}")))?;
                sync(file.temp_path())?;
                Ok(Pending::File(file))
            }
            Sink::Ffmpeg {
                file,
                mut proc,
                mut workers,
            } => {
                // Joining drops the writer, which closes ffmpeg's stdin: it finishes the file.
                let written = workers.join();
                drop(workers);
                if written.is_err() {
                    return Err(proc.failure());
                }
                proc.finish(file.temp_path())?;
                sync(file.temp_path())?;
                Ok(Pending::File(file))
            }
        }
    }
}

/// The GIF writer thread's own error, if it stopped with one (a full disk, say): ends the
/// frame channel and joins the thread. `None` if it finished cleanly.
fn gif_writer_error(
    writer: &mut Option<JoinHandle<Result<(), ExportError>>>,
    frames_tx: &mut Option<Sender<(u64, gif::Frame<'static>)>>,
) -> Option<ExportError> {
    *frames_tx = None;
    let w = writer.take()?;
    match w.join() {
        Ok(Ok(())) => None,
        Ok(Err(e)) => Some(e),
        Err(_) => Some(ExportError::Encode("the GIF writer panicked".into())),
    }
}

/// Flushes a written temporary to the disk, so a full disk is reported before the rename.
fn sync(path: &Path) -> Result<(), ExportError> {
    File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(io(path))
}

/// Whether two paths name the same file: the same inode when both exist, else the same
/// absolute path (the folder resolved, the file name compared as given).
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    if let (Ok(x), Ok(y)) = (fs::metadata(a), fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return x.dev() == y.dev() && x.ino() == y.ino();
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
enum Pending {
    File(AtomicFile),
    Dir(AtomicDir),
}

impl Pending {
    fn commit(self) -> Result<(), ExportError> {
        match self {
            Pending::File(f) => f.commit(),
            Pending::Dir(d) => d.commit(),
        }
    }
}

/// One frame as planar Y, U, V (4:2:0) for ffmpeg.
struct Yuv {
    image: yuvutils_rs::YuvPlanarImageMut<'static, u8>,
    width: u32,
}

impl Yuv {
    fn new(width: u32, height: u32) -> Self {
        Self {
            image: yuvutils_rs::YuvPlanarImageMut::alloc(
                width,
                height,
                yuvutils_rs::YuvChromaSubsampling::Yuv420,
            ),
            width,
        }
    }

    fn convert(&mut self, rgba: &[u8]) -> Result<(), ExportError> {
        yuvutils_rs::rgba_to_yuv420(
            &mut self.image,
            rgba,
            self.width * 4,
            yuvutils_rs::YuvRange::Limited,
            yuvutils_rs::YuvStandardMatrix::Bt709,
            yuvutils_rs::YuvConversionMode::Balanced,
        )
        .map_err(|e| ExportError::Encode(format!("RGBA to YUV: {e}")))
    }

    /// Writes the three planes in pieces of 1 MiB, calling `progress` after each piece.
    fn write(&self, w: &mut impl Write, progress: impl Fn()) -> std::io::Result<()> {
        for plane in [
            self.image.y_plane.borrow(),
            self.image.u_plane.borrow(),
            self.image.v_plane.borrow(),
        ] {
            for piece in plane.chunks(1 << 20) {
                w.write_all(piece)?;
                progress();
            }
        }
        Ok(())
    }
}

fn frame_delay(fps: f64) -> (u16, u16) {
    if fps.fract() == 0.0 && fps <= u16::MAX as f64 {
        (1, fps as u16)
    } else {
        (((1000.0 / fps).round() as u16).max(1), 1000)
    }
}

fn gif_writer(
    f: File,
    w: u16,
    h: u16,
    palette: &[u8],
    total: u64,
    frames: Receiver<(u64, gif::Frame<'static>)>,
) -> Result<(), ExportError> {
    let enc_err = |e: gif::EncodingError| ExportError::Encode(format!("GIF: {e}"));
    let mut enc =
        gif::Encoder::new(BufWriter::with_capacity(1 << 16, f), w, h, palette).map_err(enc_err)?;
    enc.set_repeat(gif::Repeat::Infinite).map_err(enc_err)?;
    // Frames arrive in any order from the workers; write them in order.
    let mut pending = BTreeMap::new();
    let mut next = 0u64;
    for (k, frame) in frames {
        pending.insert(k, frame);
        while let Some(frame) = pending.remove(&next) {
            enc.write_lzw_pre_encoded_frame(&frame).map_err(enc_err)?;
            next += 1;
        }
    }
    if next != total {
        return Err(ExportError::Encode(format!(
            "GIF: frame {next} never arrived"
        )));
    }
    enc.into_inner()
        .map_err(enc_err)?
        .flush()
        .map_err(|e| ExportError::Encode(format!("GIF: {e}")))
}

// ---------------------------------------------------------------------------------------------
// The trace.

struct Trace {
    file: AtomicFile,
    csv: csv::Writer<BufWriter<File>>,
    row: Vec<String>,
    /// The comparison mode: a leading `solver` column, one row per solver per frame.
    compare: bool,
}

impl Trace {
    fn create(
        path: &Path,
        segments: usize,
        compare: bool,
        force: bool,
    ) -> Result<Self, ExportError> {
        let (file, f) = AtomicFile::create(path, force)?;
        let mut csv = csv::Writer::from_writer(BufWriter::new(f));
        let mut header: Vec<String> = Vec::new();
        if compare {
            header.push("solver".into());
        }
        header.extend(
            [
                "frame",
                "target_x",
                "target_y",
                "effector_x",
                "effector_y",
                "error",
                "iterations",
                "converged",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
        header.extend((0..segments).map(|i| format!("angle_{i}")));
        csv.write_record(&header)
            .map_err(|e| ExportError::Encode(format!("{}: {e}", path.display())))?;
        Ok(Self {
            file,
            csv,
            row: Vec::new(),
            compare,
        })
    }

    fn write(&mut self, k: u64, scene: &Scene) -> Result<(), ExportError> {
        let t = scene.target();
        let e = scene.chain.effector();
        let r = scene.last_report();
        self.row.clear();
        if self.compare {
            self.row.push(scene.solver_kind().name().to_string());
        }
        self.row.push(k.to_string());
        for v in [t.x, t.y, e.x, e.y, r.error] {
            self.row.push(v.to_string());
        }
        self.row.push(r.iterations.to_string());
        self.row.push(r.converged.to_string());
        for j in scene.chain.joints() {
            self.row.push(j.angle.to_degrees().to_string());
        }
        self.csv
            .write_record(&self.row)
            .map_err(|e| ExportError::Encode(format!("trace {}: {e}", self.file.path().display())))
    }

    /// Writes out the rows; the file stays under its temporary name until committed.
    fn finish(self) -> Result<AtomicFile, ExportError> {
        let path = self.file.path().to_path_buf();
        let trace_err = |e: String| ExportError::Encode(format!("trace {}: {e}", path.display()));
        let inner = self
            .csv
            .into_inner()
            .map_err(|e| trace_err(e.error().to_string()))?;
        inner
            .into_inner()
            .map_err(|e| trace_err(e.error().to_string()))?
            .sync_all()
            .map_err(io(&path))?;
        Ok(self.file)
    }
}

// ---------------------------------------------------------------------------------------------
// The replay.

/// The scenes of a script at frame 0: one, or one per solver in the comparison mode.
pub fn scenes_of(script: &Script) -> Result<Vec<Scene>, ExportError> {
    let first = scene_of(script)?;
    if !script.solver.compare() {
        return Ok(vec![first]);
    }
    Ok(crate::solve::SolverKind::ALL
        .iter()
        .map(|&k| {
            let mut s = first.clone();
            s.set_solver(k);
            s
        })
        .collect())
}

/// The scene of a script at frame 0: its chain, solver and parameters.
pub fn scene_of(script: &Script) -> Result<Scene, ExportError> {
    let chain = script
        .chain
        .build()
        .map_err(|e| ExportError::Input(e.to_string()))?;
    let params = script
        .solver
        .params()
        .map_err(|e| ExportError::Input(e.to_string()))?;
    Ok(Scene::new(chain, script.solver.kind(), params))
}

/// Replays `script` headless and writes its frames as `opts` says. `on_frame` is called after
/// every frame written (for progress bars).
pub fn render_script(
    script: &Script,
    opts: &RenderOptions,
    mut on_frame: impl FnMut(u64, u64),
) -> Result<RenderSummary, ExportError> {
    let start = Instant::now();
    let format = opts
        .format
        .unwrap_or_else(|| Format::from_path(&opts.output));
    let fps = opts.fps.unwrap_or(script.canvas.fps);
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(ExportError::Input(format!(
            "--fps must be in (0, 1000] (got {fps})"
        )));
    }
    let total = script.frame_count_at(fps);
    let (a, b) = match opts.frames {
        None => (0, total),
        Some((a, b)) => {
            if a >= b {
                return Err(ExportError::Input(format!(
                    "--frames {a}..{b} is empty (the end is exclusive)"
                )));
            }
            if a >= total {
                return Err(ExportError::Input(format!(
                    "--frames {a}..{b} starts after the last frame ({} frames at {fps} fps)",
                    total
                )));
            }
            (a, b.min(total))
        }
    };
    let canvas = (script.canvas.width, script.canvas.height);
    let mut size = opts.size.unwrap_or(canvas);
    let max = crate::limits::MAX_SIDE;
    if size.0 == 0 || size.1 == 0 || size.0 > max || size.1 > max {
        return Err(ExportError::Input(format!(
            "--size {}x{} must be between 1x1 and {max}x{max}",
            size.0, size.1
        )));
    }
    if matches!(format, Format::Mp4 | Format::Webm) {
        // 4:2:0 video needs even sizes; grow by a pixel (the scene stays centred).
        size = (size.0 + size.0 % 2, size.1 + size.1 % 2);
    }
    let count = b - a;
    if let Some(t) = &opts.trace
        && same_file(t, &opts.output)
    {
        return Err(ExportError::Input(format!(
            "--trace {} is the output itself; give the trace another name",
            t.display()
        )));
    }
    let mut scenes = scenes_of(script)?;
    let compare = scenes.len() > 1;
    let mut trace = match &opts.trace {
        Some(p) => Some(Trace::create(
            p,
            scenes[0].chain.len(),
            compare,
            opts.force,
        )?),
        None => None,
    };
    let mut sink = Sink::open(format, &opts.output, size, fps, (a, count), opts.force)?;
    let mut style = script.style;
    if !opts.hud {
        style.hud = false;
        style.plot = false;
    }
    let mut renderer = Renderer::new(style);
    let len = (size.0 * size.1 * 4) as usize;
    let mut spare: Option<Vec<u8>> = None;
    for k in 0..b {
        check_interrupt()?;
        let target = script.target_at(k, fps);
        if !target.is_finite() {
            return Err(ExportError::Input(format!(
                "{}: [path]: the target of frame {k} is not a finite point ({}, {}); the path's numbers overflow",
                script.file.display(),
                target.x,
                target.y
            )));
        }
        for scene in &mut scenes {
            scene.step(target).map_err(|e| {
                ExportError::Input(format!("{}: frame {k}: {e}", script.file.display()))
            })?;
        }
        if k < a {
            continue;
        }
        if let Some(t) = trace.as_mut() {
            for scene in &scenes {
                t.write(k, scene)?;
            }
        }
        let mut buf = match spare.take() {
            Some(b) => b,
            None => sink.buffer(len)?,
        };
        {
            let mut pm = PixmapMut::from_bytes(&mut buf, size.0, size.1)
                .ok_or_else(|| ExportError::Input(format!("bad size {}x{}", size.0, size.1)))?;
            renderer.render_scenes(&scenes, canvas, &mut pm);
        }
        spare = sink.push(k - a, buf)?;
        on_frame(k - a + 1, count);
    }
    // Both the output and the trace are written in full before either lands: a failure of
    // one (a full disk) leaves nothing under either name.
    let output = sink.finish()?;
    let trace = trace.map(Trace::finish).transpose()?;
    check_interrupt()?;
    let trace_path = trace.as_ref().map(|t| t.path().to_path_buf());
    if let Some(t) = trace {
        t.commit()?;
    }
    if let Err(e) = output.commit() {
        if let Some(p) = trace_path {
            let _ = fs::remove_file(p);
        }
        return Err(e);
    }
    Ok(RenderSummary {
        frames: count,
        seconds: start.elapsed().as_secs_f64(),
        format,
        size,
    })
}
