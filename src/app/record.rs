//! Recordings and screenshots: what the window saves. A recording restarts the scene at
//! frame 0 from the current pose, keeps every solved frame's target, and is written as a
//! script (`script::write`) that `ikchain render` replays frame for frame; a screenshot is the
//! scene layer through the same renderer. Neither ever replaces a file.

use std::path::{Path, PathBuf};

use glam::DVec2;
use tiny_skia::PixmapMut;

use super::{App, FPS};
use crate::Error;
use crate::chain::Chain;
use crate::export::{AtomicFile, write_png};
use crate::render::Style;
use crate::scene::Scene;
use crate::solve::{SolveParams, SolverKind};

/// A file the app wrote (screenshot or recording), or failed to.
pub type SaveResult = Result<PathBuf, Error>;

pub(super) struct Recording {
    path: PathBuf,
    start: Chain,
    kind: SolverKind,
    params: SolveParams,
    style: Style,
    compare: bool,
    pub(super) samples: Vec<DVec2>,
}

impl App {
    pub(super) fn next_free(&self, stem: &str, ext: &str) -> PathBuf {
        (1..)
            .map(|k| self.out_dir.join(format!("{stem}-{k:03}.{ext}")))
            .find(|p| !p.exists())
            .expect("a free name")
    }

    pub(super) fn start_recording(&mut self) {
        let path = self.next_free("ikchain-recording", "toml");
        // A fresh scene from the current pose: frame 0 and an empty plot, as the replay starts.
        let kind = self.scene.solver_kind();
        let params = self.scene.params();
        let comparing = !self.compare.is_empty();
        if comparing {
            *self.scene.chain_mut() = self.compare[0].chain().clone();
        }
        self.scene = Scene::new(self.scene.chain().clone(), kind, params);
        if comparing {
            self.start_compare();
        }
        self.recording = Some(Recording {
            path: path.clone(),
            start: self.scene.chain().clone(),
            kind,
            params,
            style: self.renderer.style,
            compare: comparing,
            samples: Vec::new(),
        });
        self.say(format!("recording to {}", path.display()));
    }

    /// Stops a running recording and saves it (None when none was running).
    pub fn finish_recording(&mut self) -> Option<SaveResult> {
        let r = self.recording.take()?;
        let result = save_recording(&r, self.canvas);
        if let Ok(p) = &result {
            self.saved.push(p.clone());
        }
        Some(result)
    }

    /// Called when the window closes: a running recording is saved (and said in the log).
    pub fn shutdown(&mut self) -> Option<SaveResult> {
        let r = self.finish_recording();
        if let Some(Ok(p)) = &r {
            self.log.push(format!("recording saved to {}", p.display()));
        }
        r
    }

    pub(super) fn screenshot(&mut self) -> SaveResult {
        let path = self.next_free("ikchain-screenshot", "png");
        let (w, h) = self.canvas;
        let mut buf = vec![0u8; (w * h * 4) as usize];
        {
            let mut pm = PixmapMut::from_bytes(&mut buf, w, h).expect("canvas size");
            self.draw_scene(&mut pm);
        }
        write_png(&path, w, h, &buf, false)?;
        Ok(path)
    }
}

fn save_recording(r: &Recording, canvas: (u32, u32)) -> SaveResult {
    let text = crate::script::write::Recording {
        canvas,
        fps: FPS,
        start: &r.start,
        kind: r.kind,
        params: r.params,
        style: r.style,
        compare: r.compare,
        samples: &r.samples,
        path: &r.path,
    }
    .to_toml()
    .map_err(|e| Error::Encode(format!("recording: {e}")))?;
    write_text(&r.path, &text)?;
    Ok(r.path.clone())
}

pub(super) fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    use std::io::Write;
    let (file, mut f) = AtomicFile::create(path, false)?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| Error::Io {
            path: path.to_path_buf(),
            error: e,
        })?;
    file.commit()
}
