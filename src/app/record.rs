//! Recordings and screenshots: what the window saves. A recording restarts the scene at
//! frame 0 from the current pose, keeps every solved frame's target, and is written as a
//! script (`script::write`) that `ikchain render` replays frame for frame; a screenshot is the
//! scene layer through the same renderer. Neither ever replaces a file.

use std::path::{Path, PathBuf};

use glam::DVec2;
use tiny_skia::PixmapMut;

use super::{App, FPS};
use crate::Error;
use crate::model::Skeleton;
use crate::scene::Scene;
use crate::solve::{SolveParams, SolverKind};
use crate::style::Style;

/// A file the app wrote (screenshot or recording), or failed to.
pub type SaveResult = Result<PathBuf, Error>;

/// A file the app made for the shell to hand over (a web page's download).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Download {
    /// Its name, `ikchain-screenshot-001.png` and the like.
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// Where the app's files go when they are files, not downloads: the shell's folder, handed
/// to the app by the front end ([`super::App::with_files`]; the window hands it
/// `export::Folder`, which writes each file whole and never replaces one). The app itself
/// touches no file system.
pub trait Files: std::fmt::Debug {
    /// Whether `path` is taken.
    fn exists(&self, path: &Path) -> bool;
    /// Writes `bytes` under `path`, never replacing a file.
    fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), Error>;
}

/// Where screenshots and recordings go: files in a folder through [`Files`], or downloads the
/// shell takes ([`super::App::take_downloads`]).
#[derive(Debug)]
pub(super) struct Outbox {
    dir: PathBuf,
    files: Option<Box<dyn Files>>,
    downloads: Option<Vec<Download>>,
    made: u32,
}

impl Outbox {
    /// An outbox for `dir` without a place for files: everything is a download until the
    /// front end hands it one ([`Outbox::set_files`]).
    pub(super) fn new(dir: PathBuf) -> Self {
        Self {
            dir,
            downloads: Some(Vec::new()),
            files: None,
            made: 0,
        }
    }

    /// Files go to `files` from now on, not to downloads.
    pub(super) fn set_files(&mut self, files: Box<dyn Files>) {
        self.files = Some(files);
        self.downloads = None;
    }

    pub(super) fn take_downloads(&mut self) -> Vec<Download> {
        self.downloads
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    }

    /// The next free name `STEM-NNN.EXT`: in the folder, the first not taken; as downloads,
    /// numbered in order.
    pub(super) fn next_free(&mut self, stem: &str, ext: &str) -> PathBuf {
        let files = match (&self.downloads, &self.files) {
            (None, Some(files)) => files,
            _ => {
                self.made += 1;
                return PathBuf::from(format!("{stem}-{:03}.{ext}", self.made));
            }
        };
        (1..10_000)
            .map(|k| self.dir.join(format!("{stem}-{k:03}.{ext}")))
            .find(|p| !files.exists(p))
            .unwrap_or_else(|| self.dir.join(format!("{stem}.{ext}")))
    }

    /// Writes `bytes` under `path` (never replacing a file), or keeps them as a download.
    pub(super) fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), Error> {
        match (&mut self.downloads, &mut self.files) {
            (None, Some(files)) => files.write(path, bytes),
            (downloads, _) => {
                downloads.get_or_insert_with(Vec::new).push(Download {
                    name: path.display().to_string(),
                    bytes: bytes.to_vec(),
                });
                Ok(())
            }
        }
    }
}

/// A canvas as PNG bytes (RGBA, 8 bits).
fn png_bytes(w: u32, h: u32, rgba: &[u8]) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    crate::png::encode(&mut out, w, h, rgba)
        .map_err(|e| Error::Encode(format!("screenshot: {e}")))?;
    Ok(out)
}

/// A running recording: the body at its frame 0 and every frame's targets (a chain's one).
pub(super) struct Recording {
    path: PathBuf,
    start: Skeleton,
    kind: SolverKind,
    params: SolveParams,
    style: Style,
    compare: bool,
    pub(super) frames: Vec<Vec<Option<DVec2>>>,
    /// Per frame: the angle goals, degrees (empty: none that frame).
    pub(super) angles: Vec<Vec<Option<f64>>>,
    /// Per frame: the active effector (a skeleton's).
    pub(super) active: Vec<Option<usize>>,
    /// The obstacles from a frame on, when they changed during the recording.
    pub(super) obstacles: Vec<(u64, Vec<crate::model::Obstacle>)>,
}

impl App {
    pub(super) fn start_recording(&mut self) {
        let path = self.outbox.next_free("ikchain-recording", "toml");
        // A fresh scene from the current pose: frame 0 and an empty plot, as the replay starts.
        let kind = self.scene.solver_kind();
        let params = self.scene.params();
        let comparing = !self.compare.is_empty();
        if comparing {
            *self.scene.body_mut() = self.compare[0].body().clone();
        }
        self.scene = Scene::new(self.scene.body().clone(), kind, params);
        if comparing {
            self.start_compare();
        }
        self.recording = Some(Recording {
            path: path.clone(),
            start: self.scene.body().clone(),
            kind,
            params,
            style: self.renderer.style,
            compare: comparing,
            frames: Vec::new(),
            angles: Vec::new(),
            active: Vec::new(),
            obstacles: Vec::new(),
        });
        self.say(format!("recording to {}", path.display()));
    }

    /// Stops a running recording and saves it (None when none was running).
    pub fn finish_recording(&mut self) -> Option<SaveResult> {
        let r = self.recording.take()?;
        let result = save_recording(&r, self.canvas, &mut self.outbox);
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
        let path = self.outbox.next_free("ikchain-screenshot", "png");
        let (w, h) = self.canvas;
        let mut buf = vec![0u8; (w * h * 4) as usize];
        if let Some(mut pm) = PixmapMut::from_bytes(&mut buf, w, h) {
            self.draw_scene(&mut pm);
        }
        let png = png_bytes(w, h, &buf)?;
        self.outbox.write(&path, &png)?;
        Ok(path)
    }
}

fn save_recording(r: &Recording, canvas: (u32, u32), outbox: &mut Outbox) -> SaveResult {
    let text = crate::script::write::Recording {
        canvas,
        fps: FPS,
        start: &r.start,
        kind: r.kind,
        params: r.params,
        style: r.style,
        compare: r.compare,
        frames: &r.frames,
        angles: &r.angles,
        active: &r.active,
        obstacles: &r.obstacles,
        path: &r.path,
    }
    .to_toml()
    .map_err(|e| Error::Encode(format!("recording: {e}")))?;
    outbox.write(&r.path, text.as_bytes())?;
    Ok(r.path.clone())
}
