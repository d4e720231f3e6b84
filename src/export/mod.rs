//! Headless replay of a script into frames, and the frame sinks: a PNG sequence (encoded in
//! parallel), a GIF (palette from the first frame, frames mapped and LZW-compressed in parallel),
//! an APNG, and MP4/WebM through a pipe into the system `ffmpeg`.
//!
//! Nothing is lost: every output is written to a temporary file or folder beside the final one
//! and renamed at the end, an existing file or a non-empty folder is only replaced with `force`,
//! and an error halfway leaves no half file under the final name. Memory is bounded: a fixed
//! pool of frame buffers circulates between the renderer and the encoders.

mod apng;
mod atomic;
mod gif;
mod png_seq;
mod pool;
mod replay;
mod trace;
mod video;

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::Error;

pub use atomic::{AtomicFile, is_stdout, remove_live_temporaries, same_file};
pub use png_seq::write_png;
pub use replay::render_script;
pub use video::FFMPEG_STALL;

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

    /// The format an output path implies: `.gif`, `.png`/`.apng` (a file), `.mp4`, `.webm`; a
    /// folder of PNG frames for a name without an extension or one ending in `/`. Any other
    /// extension is an error naming it and the known ones (`out.avi` is no folder anyone meant).
    pub fn from_path(path: &Path) -> Result<Format, Error> {
        let raw = path.as_os_str().to_string_lossy();
        if raw.ends_with('/') || raw.ends_with(std::path::MAIN_SEPARATOR) {
            return Ok(Format::Png);
        }
        let Some(ext) = path.extension() else {
            return Ok(Format::Png);
        };
        match ext.to_string_lossy().to_ascii_lowercase().as_str() {
            "gif" => Ok(Format::Gif),
            "png" | "apng" => Ok(Format::Apng),
            "mp4" => Ok(Format::Mp4),
            "webm" => Ok(Format::Webm),
            other => Err(Error::RenderOption {
                option: "output",
                message: format!(
                    "{}: .{other} is no format ikchain writes; use .gif, .png, .apng, .mp4 or \
                     .webm, a name without an extension (or ending in /) for a folder of PNG \
                     frames, or --format to take the name as given",
                    path.display()
                ),
            }),
        }
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |error| Error::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// Set by [`interrupt`]: a render in progress stops at the next frame, removes its
/// temporaries and returns [`Error::Interrupted`].
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Asks a running render to stop (the binary calls this on Ctrl-C and SIGTERM).
pub fn interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Whether [`interrupt`] was called.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

fn check_interrupt() -> Result<(), Error> {
    if INTERRUPTED.load(Ordering::SeqCst) {
        Err(Error::Interrupted)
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

/// The sink for `format` at `path`: `size` pixels, `fps`, frames numbered from `first`,
/// `frames` of them.
fn open_sink(
    format: Format,
    path: &Path,
    size: (u32, u32),
    fps: f64,
    (first, frames): (u64, u64),
    force: bool,
) -> Result<Box<dyn FrameSink>, Error> {
    Ok(match format {
        Format::Png => Box::new(png_seq::PngSequence::create(path, size, first, force)?),
        Format::Gif => Box::new(gif::GifSink::create(path, size, fps, frames, force)?),
        Format::Apng => Box::new(apng::ApngSink::create(path, size, fps, frames, force)?),
        Format::Mp4 | Format::Webm => {
            Box::new(video::VideoSink::create(format, path, size, fps, force)?)
        }
    })
}

/// An output the replay writes frames into.
trait FrameSink {
    /// A buffer of `len` bytes to render the next frame into (from the sink's pool when it
    /// has one, so memory stays bounded).
    fn buffer(&mut self, len: usize) -> Result<Vec<u8>, Error>;
    /// Takes frame `k` (counted from the first one written); may hand the buffer back.
    fn push(&mut self, k: u64, rgba: Vec<u8>) -> Result<Option<Vec<u8>>, Error>;
    /// Writes out everything; the output stays under its temporary name until committed.
    fn finish(self: Box<Self>) -> Result<atomic::Pending, Error>;
}

/// The window's folder for screenshots and recordings: each file written beside its name and
/// moved into place whole, never replacing one (see [`AtomicFile`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct Folder;

impl crate::app::Files for Folder {
    fn exists(&self, path: &Path) -> bool {
        path.exists()
    }

    fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), Error> {
        use std::io::Write;
        let (file, mut f) = AtomicFile::create(path, false)?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .map_err(|e| Error::Io {
                path: path.to_path_buf(),
                error: e,
            })?;
        file.commit()
    }
}
