//! MP4 (H.264) and WebM (VP9) through the system `ffmpeg`: frames converted to planar 4:2:0 on
//! our side and piped in by one writer thread while the next frame renders; a watchdog stops
//! an ffmpeg that makes no progress.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::FrameSink;
use super::atomic::{AtomicFile, Pending, sync};
use super::pool::Workers;
use super::{Format, INTERRUPTED};
use crate::Error;

/// A video being encoded by ffmpeg into the temporary file.
pub(super) struct VideoSink {
    /// One thread writes frames into ffmpeg's stdin while the next frame renders.
    workers: Workers,
    proc: Ffmpeg,
    file: AtomicFile,
}

impl VideoSink {
    pub(super) fn create(
        format: Format,
        path: &Path,
        (w, h): (u32, u32),
        fps: f64,
        force: bool,
    ) -> Result<Self, Error> {
        let (file, f) = AtomicFile::create(path, force)?;
        drop(f);
        let mut cmd = Command::new("ffmpeg");
        cmd.args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
            // Frames arrive as planar 4:2:0 (BT.709, limited range), converted on our side:
            // 2.7x less through the pipe, no single-threaded swscale in ffmpeg.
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
                return Err(Error::FfmpegMissing);
            }
            Err(e) => return Err(Error::Encode(format!("cannot start ffmpeg: {e}"))),
        };
        let (proc, stdin) = Ffmpeg::start(child, file.temp_path().to_path_buf());
        let watch = Arc::clone(&proc.watch);
        let stdin = Mutex::new((Some(stdin), Yuv::new(w, h)));
        let len = (w * h * 4) as usize;
        let workers = Workers::spawn(1, len, 3, move |_, rgba| {
            let mut guard = stdin
                .lock()
                .map_err(|_| Error::Encode("ffmpeg writer panicked".into()))?;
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
                return Err(Error::Encode("ffmpeg stopped reading".into()));
            }
            Ok(())
        });
        Ok(Self {
            workers,
            proc,
            file,
        })
    }
}

impl FrameSink for VideoSink {
    fn buffer(&mut self, _len: usize) -> Result<Vec<u8>, Error> {
        let proc = &mut self.proc;
        self.workers.buffer().map_err(|_| proc.failure())
    }

    fn push(&mut self, k: u64, rgba: Vec<u8>) -> Result<Option<Vec<u8>>, Error> {
        if self.workers.send(k, rgba).is_err() {
            self.workers.join().ok();
            return Err(self.proc.failure());
        }
        Ok(None)
    }

    fn finish(self: Box<Self>) -> Result<Pending, Error> {
        let Self {
            mut workers,
            mut proc,
            file,
        } = *self;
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
    ) -> Error {
        if INTERRUPTED.load(Ordering::SeqCst) {
            return Error::Interrupted;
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
            return Error::Encode(format!(
                "ffmpeg made no progress for {} s ({what}) and was stopped{said}",
                FFMPEG_STALL.as_secs()
            ));
        }
        Error::Ffmpeg {
            status: status.map(|s| s.to_string()).unwrap_or_default(),
            stderr,
        }
    }

    /// Why ffmpeg stopped taking frames (after the writer thread has closed stdin).
    fn failure(&mut self) -> Error {
        let (status, stderr) = self.wait();
        self.stopped(status, stderr, false)
    }

    /// After the last frame: ffmpeg must exit successfully and leave a non-empty file.
    fn finish(&mut self, output: &Path) -> Result<(), Error> {
        let (status, stderr) = self.wait();
        let ok = status.is_some_and(|s| s.success());
        if !ok || INTERRUPTED.load(Ordering::SeqCst) || self.watch.stalled.load(Ordering::SeqCst) {
            return Err(self.stopped(status, stderr, true));
        }
        match fs::metadata(output) {
            Ok(m) if m.len() > 0 => Ok(()),
            Ok(_) => Err(Error::Encode(
                "ffmpeg exited successfully but wrote an empty file".into(),
            )),
            Err(_) => Err(Error::Encode(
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

    fn convert(&mut self, rgba: &[u8]) -> Result<(), Error> {
        yuvutils_rs::rgba_to_yuv420(
            &mut self.image,
            rgba,
            self.width * 4,
            yuvutils_rs::YuvRange::Limited,
            yuvutils_rs::YuvStandardMatrix::Bt709,
            yuvutils_rs::YuvConversionMode::Balanced,
        )
        .map_err(|e| Error::Encode(format!("RGBA to YUV: {e}")))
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
