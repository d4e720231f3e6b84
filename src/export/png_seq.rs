//! The PNG sequence: a folder of `frame_00000.png`, ..., encoded in parallel by the pool,
//! moved into place at the end.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::FrameSink;
use super::atomic::{AtomicDir, AtomicFile, Pending};
use super::io;
use super::pool::{Workers, pool_size, threads};
use crate::Error;

/// Frames encoded by the pool into a temporary folder.
pub(super) struct PngSequence {
    // Fields drop in order: the workers stop before the temporary folder is removed.
    workers: Workers,
    dir: AtomicDir,
    /// Frame number of the first frame written (files carry their frame numbers).
    first: u64,
}

impl PngSequence {
    pub(super) fn create(
        path: &Path,
        (w, h): (u32, u32),
        first: u64,
        force: bool,
    ) -> Result<Self, Error> {
        let len = (w * h * 4) as usize;
        let n = threads();
        let dir = AtomicDir::create(path, force)?;
        let temp = dir.temp_path().to_path_buf();
        let workers = Workers::spawn(n, len, pool_size(n, len), move |k, rgba| {
            encode_png(&temp.join(format!("frame_{k:05}.png")), w, h, rgba)
        });
        Ok(Self {
            workers,
            dir,
            first,
        })
    }
}

impl FrameSink for PngSequence {
    fn buffer(&mut self, _len: usize) -> Result<Vec<u8>, Error> {
        self.workers.buffer()
    }

    fn push(&mut self, k: u64, rgba: Vec<u8>) -> Result<Option<Vec<u8>>, Error> {
        self.workers.send(self.first + k, rgba)?;
        Ok(None)
    }

    fn finish(mut self: Box<Self>) -> Result<Pending, Error> {
        self.workers.join()?;
        let Self { dir, .. } = *self;
        Ok(Pending::Dir(dir))
    }
}

/// Writes one RGBA image as a PNG, atomically (a temporary beside it, renamed at the end);
/// an existing file is only replaced with `force`.
pub fn write_png(path: &Path, w: u32, h: u32, rgba: &[u8], force: bool) -> Result<(), Error> {
    let (file, f) = AtomicFile::create(path, force)?;
    drop(f);
    encode_png(file.temp_path(), w, h, rgba)?;
    file.commit()
}

pub(super) fn encode_png(path: &Path, w: u32, h: u32, rgba: &[u8]) -> Result<(), Error> {
    let file = File::create(path).map_err(io(path))?;
    crate::png::encode(BufWriter::with_capacity(1 << 16, file), w, h, rgba)
        .map_err(|e| Error::Encode(format!("{}: {e}", path.display())))
}
