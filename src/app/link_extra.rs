//! What a link holds beyond its record (see `link.rs`): written after it only when there is
//! any, so a link of a scene without any is the link earlier builds wrote, and every earlier
//! link still opens. Each kind is a variant of [`Extra`], later ones appended at its end.

use serde::{Deserialize, Serialize};

use super::App;
use crate::Error;
use crate::model::Skeleton;
use crate::scene::Scene;
use crate::solve::{SolveParams, SolverKind};

/// One kind of what a link holds beyond its record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) enum Extra {
    /// The app's angle goals by effector name, degrees.
    AngleGoals(Vec<(String, f64)>),
    /// Per scene (as the record's): the last frame's angle goals (degrees) and their errors
    /// (radians), the angle weight and the angle tolerance (radians).
    SceneAngles(Vec<SceneAngles>),
    /// The body's poles by effector name.
    Poles(Vec<(String, (f64, f64))>),
    /// Per scene (as the record's): its softness, pixels.
    Softness(Vec<f64>),
    /// Per scene (as the record's): its largest stretch, and its bones' lengths while some
    /// are stretched (empty: none; the record holds the rest lengths).
    Stretch(Vec<(f64, Vec<f64>)>),
    /// Per scene (as the record's): each bone's slide range (canonical order; `None`: a
    /// fixed length) and length.
    Slides(Vec<SceneSlides>),
    /// Per scene (as the record's): its rest weight and its body's rest pose (canonical).
    Rest(Vec<(f64, Vec<f64>)>),
    /// The obstacles (a circle's `[x, y, r]`, a wall's `[x1, y1, x2, y2]`), whether bones
    /// keep from each other, and per scene (as the record's) its clearance, pixels.
    World(Vec<Vec<f64>>, bool, Vec<f64>),
}

/// A scene's slide ranges and lengths (see [`Extra::Slides`]).
type SceneSlides = (Vec<Option<(f64, f64)>>, Vec<f64>);

type SceneAngles = (Vec<Option<f64>>, Vec<Option<f64>>, Option<f64>, f64);

fn scene_angles(s: &Scene) -> SceneAngles {
    let p = s.params();
    (
        s.angles().to_vec(),
        s.last_report().angle_errors.clone(),
        p.angle_weight,
        p.angle_tolerance,
    )
}

fn bad(message: String) -> Error {
    Error::Input(format!("the link is damaged: {message}"))
}

/// What `app`'s link holds beyond its record (nothing for a scene without any of it).
pub(super) fn written(app: &App) -> Vec<Extra> {
    let mut extras = Vec::new();
    if !app.angles.is_empty() {
        extras.push(Extra::AngleGoals(app.angles.clone()));
    }
    let body = app.scene.body();
    let every = || std::iter::once(&app.scene).chain(&app.compare);
    let plain = scene_angles(&Scene::new(
        body.clone(),
        SolverKind::Gradient,
        Default::default(),
    ));
    if every().any(|s| scene_angles(s) != plain) {
        extras.push(Extra::SceneAngles(every().map(scene_angles).collect()));
    }
    let poles: Vec<_> = body
        .effectors()
        .iter()
        .filter_map(|e| e.pole.map(|p| (e.name.clone(), (p.x, p.y))))
        .collect();
    if !poles.is_empty() {
        extras.push(Extra::Poles(poles));
    }
    if every().any(|s| s.body().slides()) {
        let slides = |s: &Scene| {
            let b = s.body();
            let ranges = b.joints().iter().map(|j| j.slide.map(|r| (r.min, r.max)));
            (ranges.collect(), b.lengths())
        };
        extras.push(Extra::Slides(every().map(slides).collect()));
    }
    if every().any(|s| s.params().rest_weight > 0.0) {
        let rest = |s: &Scene| {
            let b = s.body();
            let pose = b.rest_pose().map_or_else(|| b.angles(), <[f64]>::to_vec);
            (s.params().rest_weight, pose)
        };
        extras.push(Extra::Rest(every().map(rest).collect()));
    }
    let stretch = |s: &Scene| (s.params().stretch, s.body().stretched_lengths());
    if every().any(|s| stretch(s) != (1.0, Vec::new())) {
        extras.push(Extra::Stretch(every().map(stretch).collect()));
    }
    if body.has_world() || every().any(|s| s.params().clearance != 0.0) {
        use crate::model::Obstacle;
        let list = (body.obstacles().iter())
            .map(|o| match *o {
                Obstacle::Circle { center, radius } => vec![center.x, center.y, radius],
                Obstacle::Segment { a, b } => vec![a.x, a.y, b.x, b.y],
            })
            .collect();
        let clearances = every().map(|s| s.params().clearance).collect();
        extras.push(Extra::World(list, body.self_collision(), clearances));
    }
    if every().any(|s| s.params().softness != 0.0) {
        extras.push(Extra::Softness(
            every().map(|s| s.params().softness).collect(),
        ));
    }
    extras
}

/// Puts `extras` into `scenes` (on `structure`'s effectors); the app's angle goals.
pub(super) fn put(
    extras: &[Extra],
    scenes: &mut [Scene],
    structure: &Skeleton,
) -> Result<Vec<(String, f64)>, Error> {
    let names = structure.effector_names();
    let mut angles = Vec::new();
    for extra in extras {
        match extra {
            Extra::AngleGoals(a) => {
                if a.iter().any(|(n, d)| !names.contains(n) || !d.is_finite()) {
                    return Err(bad("an angle goal that fits no effector".into()));
                }
                angles = a.clone();
            }
            Extra::SceneAngles(per) => {
                if per.len() != scenes.len() {
                    return Err(bad("its angle goals do not fit its scenes".into()));
                }
                for (s, (goals, errors, weight, tolerance)) in scenes.iter_mut().zip(per) {
                    let params = SolveParams {
                        angle_weight: *weight,
                        angle_tolerance: *tolerance,
                        ..s.params()
                    };
                    s.set_params(params)?;
                    s.restore_angles(goals.clone(), errors.clone())?;
                }
            }
            Extra::Poles(poles) => {
                for (name, (x, y)) in poles {
                    let p = glam::DVec2::new(*x, *y);
                    crate::model::check_point("a pole", p)?;
                    let e = structure
                        .effector_index(name)
                        .ok_or_else(|| bad(format!("a pole on {name}, which is no effector")))?;
                    for s in scenes.iter_mut() {
                        s.body_mut().set_pole(e, Some(p))?;
                    }
                }
            }
            Extra::Slides(per) => {
                if per.len() != scenes.len() {
                    return Err(bad("its slides do not fit its scenes".into()));
                }
                for (s, (ranges, lengths)) in scenes.iter_mut().zip(per) {
                    let body = s.body_mut();
                    if ranges.len() != body.len() || lengths.len() != body.len() {
                        return Err(bad("slides that do not fit its bones".into()));
                    }
                    for (c, (range, &length)) in ranges.iter().zip(lengths).enumerate() {
                        let joint = crate::model::Joint {
                            length,
                            slide: range.map(|(min, max)| crate::model::Slide { min, max }),
                            ..body.joints()[c]
                        };
                        body.set_joint(c, joint)?;
                    }
                }
            }
            Extra::Rest(per) => {
                if per.len() != scenes.len() {
                    return Err(bad("its rest pose does not fit its scenes".into()));
                }
                for (s, (weight, pose)) in scenes.iter_mut().zip(per) {
                    s.set_params(SolveParams {
                        rest_weight: *weight,
                        ..s.params()
                    })?;
                    let body = s.body_mut();
                    if pose.len() != body.len() {
                        return Err(bad("a rest pose that does not fit its bones".into()));
                    }
                    let given: Vec<f64> =
                        (0..body.len()).map(|k| pose[body.canonical(k)]).collect();
                    body.set_rest_pose(&given)?;
                }
            }
            Extra::Stretch(per) => {
                if per.len() != scenes.len() {
                    return Err(bad("its stretch does not fit its scenes".into()));
                }
                for (s, (stretch, lengths)) in scenes.iter_mut().zip(per) {
                    s.set_params(SolveParams {
                        stretch: *stretch,
                        ..s.params()
                    })?;
                    if !s.body_mut().set_stretched_lengths(lengths) {
                        return Err(bad("stretched lengths that do not fit its bones".into()));
                    }
                }
            }
            Extra::World(list, self_collision, clearances) => {
                use crate::model::Obstacle;
                if clearances.len() != scenes.len() {
                    return Err(bad("its clearances do not fit its scenes".into()));
                }
                let obstacles = (list.iter())
                    .map(|v| match v[..] {
                        [x, y, r] => Obstacle::circle(x, y, r),
                        [x1, y1, x2, y2] => Obstacle::segment(x1, y1, x2, y2),
                        _ => Err("an obstacle of neither 3 nor 4 numbers".into()),
                    })
                    .collect::<Result<Vec<_>, String>>()
                    .map_err(bad)?;
                for (s, &clearance) in scenes.iter_mut().zip(clearances) {
                    s.set_params(SolveParams {
                        clearance,
                        ..s.params()
                    })?;
                    let body = s.body_mut();
                    body.set_obstacles(obstacles.clone());
                    body.set_self_collision(*self_collision);
                    body.check_free(clearance)?;
                }
            }
            Extra::Softness(per) => {
                if per.len() != scenes.len() {
                    return Err(bad("its softness does not fit its scenes".into()));
                }
                for (s, &softness) in scenes.iter_mut().zip(per) {
                    s.set_params(SolveParams {
                        softness,
                        ..s.params()
                    })?;
                }
            }
        }
    }
    Ok(angles)
}
