//! The trace: one CSV row per rendered frame (per solver in the comparison mode), written
//! beside the output and landing with it.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::atomic::AtomicFile;
use super::io;
use crate::Error;
use crate::model::Skeleton;
use crate::scene::Scene;

/// The `--trace` CSV being written.
pub(super) struct Trace {
    file: AtomicFile,
    csv: csv::Writer<BufWriter<File>>,
    row: Vec<String>,
    /// The comparison mode: a leading `solver` column, one row per solver per frame.
    compare: bool,
    /// A chain's columns (one target, one effector), not a skeleton's per-effector ones.
    chain: bool,
    /// The script has angle goals: `target_angle` and `effector_angle` columns (a skeleton's
    /// per effector).
    angles: bool,
    /// The sliding bones (in file order, a chain's by joint index): a `length_I` column each.
    slides: Vec<usize>,
}

impl Trace {
    /// The temporary file with its header written.
    fn open(
        path: &Path,
        header: &[String],
        (compare, chain, angles): (bool, bool, bool),
        force: bool,
        slides: Vec<usize>,
    ) -> Result<Self, Error> {
        let (file, f) = AtomicFile::create(path, force)?;
        let mut csv = csv::Writer::from_writer(BufWriter::new(f));
        let mut header = header.to_vec();
        header.extend(slides.iter().map(|i| format!("length_{i}")));
        csv.write_record(&header)
            .map_err(|e| Error::Encode(format!("{}: {e}", path.display())))?;
        Ok(Self {
            file,
            csv,
            row: Vec::new(),
            compare,
            chain,
            angles,
            slides,
        })
    }

    /// The temporary file with the header of `body`'s trace: a chain's (see
    /// [`Trace::chain_header`]) or a skeleton's (see [`Trace::skeleton_header`]), whatever its
    /// effector count.
    pub(super) fn create(
        path: &Path,
        body: &Skeleton,
        (compare, angles): (bool, bool),
        force: bool,
    ) -> Result<Self, Error> {
        // One of the three places that ask whether a body is a chain: the trace format has a
        // chain's columns (unprefixed, one error) since before skeletons, and keeps them.
        let chain = body.is_chain();
        let header = if chain {
            Self::chain_header(body.len(), compare, angles)
        } else {
            Self::skeleton_header(body, compare, angles)
        };
        let slides = (0..body.len())
            .filter(|&k| body.joints()[body.canonical(k)].slide.is_some())
            .collect();
        Self::open(path, &header, (compare, chain, angles), force, slides)
    }

    /// A chain's trace: `frame, target_x, target_y, effector_x, effector_y, error,
    /// iterations, converged` and every joint's angle; with angle goals, then `target_angle`
    /// (empty in a frame without one) and `effector_angle`, degrees.
    fn chain_header(segments: usize, compare: bool, angles: bool) -> Vec<String> {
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
        if angles {
            header.extend(["target_angle".to_string(), "effector_angle".to_string()]);
        }
        header
    }

    /// Effector `e`'s angle goal of the last frame (empty: none) and its bone's direction,
    /// degrees in (-180, 180].
    fn push_angles(&mut self, scene: &Scene, e: usize) {
        let goal = scene.angles().get(e).copied().flatten();
        self.row
            .push(goal.map_or(String::new(), |a| crate::model::wrap_degrees(a).to_string()));
        let sk = scene.body();
        let dir = sk.absolute_angle(sk.effectors()[e].bone);
        self.row
            .push(crate::model::wrap_angle(dir).to_degrees().to_string());
    }

    /// A skeleton's trace: per effector (in `effectors` order) `NAME.target_x, NAME.target_y,
    /// NAME.effector_x, NAME.effector_y, NAME.error`, then `error` (the largest),
    /// `iterations`, `converged` and every bone's angle in file order; with angle goals, then
    /// per effector `NAME.target_angle` and `NAME.effector_angle`.
    fn skeleton_header(skeleton: &Skeleton, compare: bool, angles: bool) -> Vec<String> {
        let mut header: Vec<String> = Vec::new();
        if compare {
            header.push("solver".into());
        }
        header.push("frame".into());
        for name in skeleton.effector_names() {
            for col in ["target_x", "target_y", "effector_x", "effector_y", "error"] {
                header.push(format!("{name}.{col}"));
            }
        }
        header.extend(
            ["error", "iterations", "converged"]
                .iter()
                .map(|s| s.to_string()),
        );
        header.extend((0..skeleton.len()).map(|i| format!("angle_{i}")));
        if angles {
            for name in skeleton.effector_names() {
                header.push(format!("{name}.target_angle"));
                header.push(format!("{name}.effector_angle"));
            }
        }
        header
    }

    /// One row of `scene` after solve `k`, in the columns of the header.
    pub(super) fn write(&mut self, k: u64, scene: &Scene) -> Result<(), Error> {
        if self.chain {
            self.write_chain(k, scene)
        } else {
            self.write_skeleton(k, scene)
        }
    }

    fn write_skeleton(&mut self, k: u64, scene: &Scene) -> Result<(), Error> {
        let sk = scene.body();
        let tips = sk.effector_positions();
        let r = scene.last_report();
        self.row.clear();
        if self.compare {
            self.row.push(scene.solver_kind().name().to_string());
        }
        self.row.push(k.to_string());
        for &e in sk.user_order() {
            match scene.targets().get(e).copied().flatten() {
                Some(t) => {
                    self.row.push(t.x.to_string());
                    self.row.push(t.y.to_string());
                }
                None => {
                    self.row.push(String::new());
                    self.row.push(String::new());
                }
            }
            self.row.push(tips[e].x.to_string());
            self.row.push(tips[e].y.to_string());
            self.row
                .push(r.errors[e].map_or(String::new(), |d| d.to_string()));
        }
        self.row.push(r.error.to_string());
        self.row.push(r.iterations.to_string());
        self.row.push(r.converged.to_string());
        for a in sk.angles_in_file_order() {
            self.row.push(a.to_degrees().to_string());
        }
        if self.angles {
            for &e in sk.user_order() {
                self.push_angles(scene, e);
            }
        }
        self.push_lengths(sk);
        self.csv
            .write_record(&self.row)
            .map_err(|e| Error::Encode(format!("trace {}: {e}", self.file.path().display())))
    }

    fn write_chain(&mut self, k: u64, scene: &Scene) -> Result<(), Error> {
        let t = scene.target();
        let e = scene.body().effector();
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
        for j in scene.body().joints() {
            self.row.push(j.angle.to_degrees().to_string());
        }
        if self.angles {
            self.push_angles(scene, 0);
        }
        self.push_lengths(scene.body());
        self.csv
            .write_record(&self.row)
            .map_err(|e| Error::Encode(format!("trace {}: {e}", self.file.path().display())))
    }

    /// Every sliding bone's length (the `length_I` columns).
    fn push_lengths(&mut self, sk: &Skeleton) {
        for &k in &self.slides {
            let l = sk
                .joints()
                .get(sk.canonical(k))
                .map_or(f64::NAN, |j| j.length);
            self.row.push(l.to_string());
        }
    }

    /// Writes out the rows; the file stays under its temporary name until committed.
    pub(super) fn finish(self) -> Result<AtomicFile, Error> {
        let path = self.file.path().to_path_buf();
        let trace_err = |e: String| Error::Encode(format!("trace {}: {e}", path.display()));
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
