//! The APNG: frames encoded in order into one animated PNG (a plain PNG for one frame).

use std::fs::File;
use std::path::Path;

use super::FrameSink;
use super::atomic::{AtomicFile, Pending, sync};
use crate::Error;

/// An animated PNG written frame by frame.
pub(super) struct ApngSink {
    /// Unbuffered: png's writer would drop a buffer's last flush, and its error with it.
    writer: png::Writer<File>,
    file: AtomicFile,
}

impl ApngSink {
    pub(super) fn create(
        path: &Path,
        (w, h): (u32, u32),
        fps: f64,
        frames: u64,
        force: bool,
    ) -> Result<Self, Error> {
        let (file, f) = AtomicFile::create(path, force)?;
        let mut enc = png::Encoder::new(f, w, h);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        enc.set_filter(png::Filter::Up);
        let enc_err = |e: png::EncodingError| Error::Encode(format!("APNG: {e}"));
        if frames > 1 {
            let frames32 = u32::try_from(frames)
                .map_err(|_| Error::Input(format!("too many frames for APNG: {frames}")))?;
            enc.set_animated(frames32, 0).map_err(enc_err)?;
            let (num, den) = frame_delay(fps);
            enc.set_frame_delay(num, den).map_err(enc_err)?;
        }
        let writer = enc.write_header().map_err(enc_err)?;
        Ok(Self { writer, file })
    }
}

impl FrameSink for ApngSink {
    fn buffer(&mut self, len: usize) -> Result<Vec<u8>, Error> {
        Ok(vec![0; len])
    }

    fn push(&mut self, k: u64, rgba: Vec<u8>) -> Result<Option<Vec<u8>>, Error> {
        self.writer
            .write_image_data(&rgba)
            .map_err(|e| Error::Encode(format!("APNG frame {k}: {e}")))?;
        Ok(Some(rgba))
    }

    fn finish(self: Box<Self>) -> Result<Pending, Error> {
        let Self { writer, file } = *self;
        writer
            .finish()
            .map_err(|e| Error::Encode(format!("APNG: {e}")))?;
        sync(file.temp_path())?;
        Ok(Pending::File(file))
    }
}

/// The frame delay as a fraction of a second: `1/fps` for whole rates, else in milliseconds.
fn frame_delay(fps: f64) -> (u16, u16) {
    if fps.fract() == 0.0 && fps <= u16::MAX as f64 {
        (1, fps as u16)
    } else {
        (((1000.0 / fps).round() as u16).max(1), 1000)
    }
}
