//! A bounded pool of frame buffers and the encoder threads they go to. Frames travel on a
//! bounded multi-consumer channel (crossbeam-channel), so every encoder takes the next frame
//! without a lock around the receiver.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, bounded, unbounded};
use std::thread::JoinHandle;
use std::time::Duration;

use super::check_interrupt;
use crate::Error;

type Job = (u64, Vec<u8>);

pub(super) struct Workers {
    tx: Option<Sender<Job>>,
    free: Receiver<Vec<u8>>,
    free_tx: Sender<Vec<u8>>,
    handles: Vec<JoinHandle<Result<(), Error>>>,
    made: usize,
    max: usize,
    len: usize,
    failed: Arc<AtomicBool>,
}

impl Workers {
    /// `n` threads each running `work(index, rgba)` on frames of `len` bytes; at most
    /// `max_buffers` frames exist at once.
    pub(super) fn spawn<F>(n: usize, len: usize, max_buffers: usize, work: F) -> Self
    where
        F: Fn(u64, &[u8]) -> Result<(), Error> + Send + Sync + 'static,
    {
        let (tx, rx) = bounded::<Job>(max_buffers);
        let (free_tx, free) = unbounded();
        let work = Arc::new(work);
        let failed = Arc::new(AtomicBool::new(false));
        let handles = (0..n)
            .map(|_| {
                let rx = rx.clone();
                let free_tx = free_tx.clone();
                let work = Arc::clone(&work);
                let failed = Arc::clone(&failed);
                std::thread::spawn(move || {
                    // Until the sender is dropped (the render is done) and the queue empty.
                    for (k, buf) in rx.iter() {
                        if let Err(e) = work(k, &buf) {
                            failed.store(true, Ordering::SeqCst);
                            return Err(e);
                        }
                        let _ = free_tx.send(buf);
                    }
                    Ok(())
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
    pub(super) fn buffer(&mut self) -> Result<Vec<u8>, Error> {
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
                        .unwrap_or_else(|| Error::Encode("the encoders stopped".into())));
                }
            }
        }
    }

    pub(super) fn send(&mut self, k: u64, buf: Vec<u8>) -> Result<(), Error> {
        if self.failed.load(Ordering::SeqCst) {
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| Error::Encode("the encoders stopped".into())));
        }
        let tx = self.tx.as_ref().expect("not finished");
        if tx.send((k, buf)).is_err() {
            return Err(self
                .join()
                .err()
                .unwrap_or_else(|| Error::Encode("the encoders stopped".into())));
        }
        Ok(())
    }

    /// Waits for every frame to be encoded; the first error wins.
    pub(super) fn join(&mut self) -> Result<(), Error> {
        self.tx = None;
        let _ = &self.free_tx;
        let mut result = Ok(());
        for h in self.handles.drain(..) {
            let r = h
                .join()
                .unwrap_or_else(|_| Err(Error::Encode("an encoder thread panicked".into())));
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

/// Frame buffers in flight: two per encoder and one rendering, but no more than about 512 MiB
/// of them (a 16384x16384 frame is 1 GiB), and at least one.
pub(super) fn pool_size(threads: usize, frame_bytes: usize) -> usize {
    (2 * threads + 1)
        .min((512 << 20) / frame_bytes.max(1))
        .max(1)
}

pub(super) fn threads() -> usize {
    std::thread::available_parallelism().map_or(2, |n| n.get())
}
