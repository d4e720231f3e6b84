//! What every output format is to the replay: a place that takes frames in order and, at
//! the end, leaves its output written in full under a temporary name.

use std::path::Path;

use super::Format;
use super::apng::ApngSink;
use super::atomic::Pending;
use super::gif::GifSink;
use super::png_seq::PngSequence;
use super::video::VideoSink;
use crate::Error;

/// An output the replay writes frames into.
pub(super) trait FrameSink {
    /// A buffer of `len` bytes to render the next frame into (from the sink's pool when it
    /// has one, so memory stays bounded).
    fn buffer(&mut self, len: usize) -> Result<Vec<u8>, Error>;
    /// Takes frame `k` (counted from the first one written); may hand the buffer back.
    fn push(&mut self, k: u64, rgba: Vec<u8>) -> Result<Option<Vec<u8>>, Error>;
    /// Writes out everything; the output stays under its temporary name until committed.
    fn finish(self: Box<Self>) -> Result<Pending, Error>;
}

/// The sink for `format` at `path`: `size` pixels, `fps`, frames numbered from `first`,
/// `frames` of them.
pub(super) fn open(
    format: Format,
    path: &Path,
    size: (u32, u32),
    fps: f64,
    (first, frames): (u64, u64),
    force: bool,
) -> Result<Box<dyn FrameSink>, Error> {
    Ok(match format {
        Format::Png => Box::new(PngSequence::create(path, size, first, force)?),
        Format::Gif => Box::new(GifSink::create(path, size, fps, frames, force)?),
        Format::Apng => Box::new(ApngSink::create(path, size, fps, frames, force)?),
        Format::Mp4 | Format::Webm => Box::new(VideoSink::create(format, path, size, fps, force)?),
    })
}
