//! Skeleton files (`[skeleton]` with `[[skeleton.bone]]`, and `[solver]`) and skeleton target
//! CSVs (`NAME.x,NAME.y` columns). Every error names file:line:col and the field, or
//! file:line for a CSV.

use std::path::Path;

use glam::DVec2;
use serde::Deserialize;
use toml::Spanned;

use crate::error::{Error, Num};
use crate::limits::{MAX_ANGLE_DEG, MAX_COORD};
use crate::lsystem::LSystem;
use crate::model::{BoneSpec, Skeleton};
use crate::model::{Joint, Limits};
use crate::settings::{Numbers, Origin, RawSolver, SolverSettings, Source, read_input};

/// `[skeleton]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSkeleton {
    base: Option<Spanned<Numbers<2>>>,
    effectors: Option<Spanned<Vec<String>>>,
    #[serde(default)]
    bone: Vec<Spanned<RawBone>>,
    lsystem: Option<Spanned<RawLsystem>>,
    /// Bones that share no joint are kept from crossing each other.
    self_collision: Option<bool>,
}

/// `[skeleton.lsystem]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLsystem {
    axiom: Spanned<String>,
    #[serde(default)]
    rules: std::collections::BTreeMap<String, Spanned<String>>,
    iterations: Option<Spanned<u32>>,
    angle: Spanned<f64>,
    length: Spanned<f64>,
    length_scale: Option<Spanned<f64>>,
    limits: Option<Spanned<Vec<Numbers<2>>>>,
    stiffness: Option<Spanned<Vec<f64>>>,
}

impl RawLsystem {
    /// The bones it grows, with errors at their fields.
    fn bones(&self, src: &Source, table: &str) -> Result<Vec<BoneSpec>, Error> {
        let key = |f: &str| format!("{table}.lsystem.{f}");
        let at =
            |s: std::ops::Range<usize>, f: &str, m: String| Error::at(&src.origin(s, &key(f)), m);
        let finite_pos = |v: &Spanned<f64>, f: &str| -> Result<f64, Error> {
            let x = *v.get_ref();
            if x.is_finite() && x > 0.0 && x <= MAX_COORD {
                Ok(x)
            } else {
                Err(at(
                    v.span(),
                    f,
                    format!(
                        "must be a finite number > 0 and at most {} (got {})",
                        Num(crate::limits::MAX_WEIGHT),
                        Num(x)
                    ),
                ))
            }
        };
        let mut rules = Vec::with_capacity(self.rules.len());
        for (k, v) in &self.rules {
            let mut c = k.chars();
            match (c.next(), c.next()) {
                (Some(sym), None) => rules.push((sym, v.get_ref().clone())),
                _ => {
                    return Err(at(
                        v.span(),
                        "rules",
                        format!("the rule {k:?} must rewrite one symbol"),
                    ));
                }
            }
        }
        crate::lsystem::brackets(self.axiom.get_ref())
            .map_err(|e| at(self.axiom.span(), "axiom", e))?;
        for (k, v) in &self.rules {
            crate::lsystem::brackets(v.get_ref())
                .map_err(|e| at(v.span(), "rules", format!("the rule {k:?}: {e}")))?;
        }
        let angle = *self.angle.get_ref();
        if !angle.is_finite() || angle.abs() > 360.0 {
            return Err(at(
                self.angle.span(),
                "angle",
                format!(
                    "must be a finite number of degrees within -360..360 (got {})",
                    Num(angle)
                ),
            ));
        }
        let stiffness = match &self.stiffness {
            Some(s) => {
                if let Some(v) = s.get_ref().iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                    return Err(at(
                        s.span(),
                        "stiffness",
                        format!(
                            "every stiffness must be a finite number >= 0 (got {})",
                            Num(*v)
                        ),
                    ));
                }
                s.get_ref().clone()
            }
            None => Vec::new(),
        };
        let limits = match &self.limits {
            Some(l) => {
                let mut v = Vec::new();
                for n in l.get_ref() {
                    let [a, b] = n.0;
                    Limits::from_degrees(a, b)
                        .map_err(|e| at(l.span(), "limits", e.to_string()))?;
                    v.push(Some((a, b)));
                }
                v
            }
            None => Vec::new(),
        };
        let system = LSystem {
            axiom: self.axiom.get_ref().clone(),
            rules,
            iterations: self.iterations.as_ref().map_or(0, |i| *i.get_ref()),
            angle,
            length: finite_pos(&self.length, "length")?,
            length_scale: match &self.length_scale {
                Some(s) => finite_pos(s, "length_scale")?,
                None => 1.0,
            },
            limits,
            stiffness,
        };
        let span = self
            .iterations
            .as_ref()
            .map_or(self.axiom.span(), |i| i.span());
        system.bones().map_err(|m| {
            at(
                span,
                if self.iterations.is_some() {
                    "iterations"
                } else {
                    "axiom"
                },
                m,
            )
        })
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBone {
    name: Spanned<String>,
    parent: Option<Spanned<String>>,
    length: Spanned<f64>,
    angle: Option<Spanned<f64>>,
    /// The start angle in exact radians (what recordings write), instead of `angle`.
    angle_rad: Option<Spanned<f64>>,
    limits: Option<Spanned<Numbers<2>>>,
    /// Limits in exact radians (what recordings write), instead of `limits`.
    limits_rad: Option<Spanned<Numbers<2>>>,
    stiffness: Option<Spanned<f64>>,
    weight: Option<Spanned<f64>>,
    /// The effector's pole, `[x, y]`.
    pole: Option<Spanned<Numbers<2>>>,
    /// A sliding bone's length range, `[min, max]` pixels.
    slide: Option<Spanned<Numbers<2>>>,
    /// Its rest angle, degrees (relative, as `angle`).
    rest: Option<Spanned<f64>>,
    /// Its rest angle in exact radians (what recordings write), instead of `rest`.
    rest_rad: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SkeletonFile {
    skeleton: Option<Spanned<RawSkeleton>>,
    #[serde(default)]
    solver: RawSolver,
    obstacle: Option<toml::Value>,
}

impl RawSkeleton {
    /// The skeleton, with every error at its file:line:col and field. `default_base` is used
    /// when `base` is not given.
    pub(crate) fn build(
        &self,
        src: &Source,
        table: &str,
        span: std::ops::Range<usize>,
        default_base: DVec2,
    ) -> Result<Skeleton, Error> {
        let mut body = self.build_bones(src, table, span, default_base)?;
        body.set_self_collision(self.self_collision.unwrap_or(false));
        Ok(body)
    }

    /// The bones of [`RawSkeleton::build`].
    fn build_bones(
        &self,
        src: &Source,
        table: &str,
        span: std::ops::Range<usize>,
        default_base: DVec2,
    ) -> Result<Skeleton, Error> {
        let base = match &self.base {
            Some(b) => DVec2::from(b.get_ref().0),
            None => default_base,
        };
        if let Some(ls) = &self.lsystem {
            if !self.bone.is_empty() {
                return Err(Error::at(
                    &src.origin(ls.span(), &format!("{table}.lsystem")),
                    "give either [[skeleton.bone]] tables or [skeleton.lsystem], not both",
                ));
            }
            let bones = ls.get_ref().bones(src, table)?;
            let effectors = self.effectors.as_ref().map(|e| e.get_ref().clone());
            return Skeleton::new(base, bones, effectors.as_deref()).map_err(|e| {
                let origin = match (&e, &self.effectors) {
                    (
                        Error::BadSkeleton {
                            field: "effectors", ..
                        },
                        Some(ef),
                    ) => src.origin(ef.span(), &format!("{table}.effectors")),
                    _ => src.origin(ls.span(), &format!("{table}.lsystem")),
                };
                Error::at(&origin, e.to_string())
            });
        }
        let mut bones = Vec::with_capacity(self.bone.len());
        for (k, b) in self.bone.iter().enumerate() {
            let b = b.get_ref();
            let key = |f: &str| format!("{table}.bone[{k}].{f}");
            if let (Some(_), Some(r)) = (&b.angle, &b.angle_rad) {
                return Err(Error::at(
                    &src.origin(r.span(), &key("angle_rad")),
                    "give angle (degrees) or angle_rad, not both",
                ));
            }
            if let (Some(_), Some(r)) = (&b.limits, &b.limits_rad) {
                return Err(Error::at(
                    &src.origin(r.span(), &key("limits_rad")),
                    "give limits (degrees) or limits_rad, not both",
                ));
            }
            let angle = match (&b.angle, &b.angle_rad) {
                (None, Some(r)) => {
                    let v = *r.get_ref();
                    if !v.is_finite() || v.abs() > MAX_ANGLE_DEG.to_radians() {
                        return Err(Error::at(
                            &src.origin(r.span(), &key("angle_rad")),
                            format!(
                                "angle_rad must be a finite number of radians, at most the equivalent of 1e9 degrees (got {})",
                                Num(v)
                            ),
                        ));
                    }
                    v
                }
                (Some(a), _) => {
                    let deg = *a.get_ref();
                    if !deg.is_finite() {
                        return Err(Error::at(
                            &src.origin(a.span(), &key("angle")),
                            format!(
                                "angle must be a finite number of degrees (got {})",
                                Num(deg)
                            ),
                        ));
                    }
                    // Reduced exactly in degrees first, as a chain's angles are: any size.
                    (deg % 360.0).to_radians()
                }
                (None, None) => 0.0,
            };
            let limits = match (&b.limits, &b.limits_rad) {
                (Some(l), _) => {
                    let [min, max] = l.get_ref().0;
                    Some(Limits::from_degrees(min, max).map_err(|e| {
                        Error::at(&src.origin(l.span(), &key("limits")), e.to_string())
                    })?)
                }
                (None, Some(l)) => {
                    let [min, max] = l.get_ref().0;
                    Some(Limits::new(min, max).map_err(|e| {
                        Error::at(&src.origin(l.span(), &key("limits_rad")), e.to_string())
                    })?)
                }
                (None, None) => None,
            };
            bones.push(BoneSpec {
                name: b.name.get_ref().clone(),
                parent: b.parent.as_ref().map(|p| p.get_ref().clone()),
                joint: Joint {
                    length: *b.length.get_ref(),
                    angle,
                    limits,
                    stiffness: b.stiffness.as_ref().map_or(0.0, |s| *s.get_ref()),
                    slide: b.slide.as_ref().map(|s| {
                        let [min, max] = s.get_ref().0;
                        crate::model::Slide { min, max }
                    }),
                },
                weight: b.weight.as_ref().map(|w| *w.get_ref()),
                pole: b.pole.as_ref().map(|p| {
                    let Numbers([x, y]) = *p.get_ref();
                    DVec2::new(x, y)
                }),
                rest: match (&b.rest, &b.rest_rad) {
                    // Degrees of any size, reduced exactly first (a non-finite one is
                    // left for the model's check to name).
                    (Some(r), _) => Some(reduced_radians(*r.get_ref())),
                    (None, Some(r)) => Some(*r.get_ref()),
                    (None, None) => None,
                },
            });
        }
        let effectors = self.effectors.as_ref().map(|e| e.get_ref().clone());
        let sk = Skeleton::new(base, bones, effectors.as_deref()).map_err(|e| match e {
            Error::BadSkeleton {
                bone,
                field,
                message,
            } => {
                let origin = self.origin_of(src, table, &span, bone, field);
                Error::at(&origin, message)
            }
            Error::NonFinite { .. } | Error::TooLarge { .. } if self.base.is_some() => {
                let b = self.base.as_ref().map(|b| b.span()).unwrap_or(span.clone());
                Error::at(&src.origin(b, &format!("{table}.base")), e.to_string())
            }
            e => Error::at(&src.origin(span.clone(), table), e.to_string()),
        })?;
        // A weight weighs an effector's distance, a pole bends its path: on any other bone
        // either would be ignored.
        for (k, b) in self.bone.iter().enumerate() {
            let b = b.get_ref();
            let given = [("weight", b.weight.is_some()), ("pole", b.pole.is_some())];
            for (field, _) in given.iter().filter(|g| g.1) {
                if sk.effector_index(b.name.get_ref()).is_none() {
                    let origin = self.origin_of(src, table, &span, Some(k), field);
                    return Err(Error::at(
                        &origin,
                        format!(
                            "bone {} is no effector, so a {field} would do nothing (the effectors: {})",
                            b.name.get_ref(),
                            crate::model::name_list(&sk.effector_names())
                        ),
                    ));
                }
            }
        }
        Ok(sk)
    }

    /// Where a skeleton error points: the bone's field, the effectors list, or the table.
    fn origin_of(
        &self,
        src: &Source,
        table: &str,
        span: &std::ops::Range<usize>,
        bone: Option<usize>,
        field: &str,
    ) -> Origin {
        if let Some(k) = bone
            && let Some(b) = self.bone.get(k)
        {
            let raw = b.get_ref();
            let at = match field {
                "name" => Some(raw.name.span()),
                "parent" => raw.parent.as_ref().map(|p| p.span()),
                "length" => Some(raw.length.span()),
                "angle" => raw.angle.as_ref().map(|a| a.span()),
                "limits" => raw.limits.as_ref().map(|l| l.span()),
                "stiffness" => raw.stiffness.as_ref().map(|s| s.span()),
                "weight" => raw.weight.as_ref().map(|w| w.span()),
                "pole" => raw.pole.as_ref().map(|p| p.span()),
                "slide" => raw.slide.as_ref().map(|p| p.span()),
                "rest" => raw
                    .rest
                    .as_ref()
                    .or(raw.rest_rad.as_ref())
                    .map(|p| p.span()),
                _ => None,
            }
            .unwrap_or(b.span());
            return src.origin(at, &format!("{table}.bone[{k}].{field}"));
        }
        match (field, &self.effectors) {
            ("effectors", Some(e)) => src.origin(e.span(), &format!("{table}.effectors")),
            ("bone", _) => src.origin(span.clone(), &format!("{table}.bone")),
            _ => src.origin(span.clone(), table),
        }
    }
}

/// Parses a skeleton file's text: `[skeleton]` (required) and `[solver]`.
pub fn parse_skeleton_file(src: &Source) -> Result<(Skeleton, SolverSettings), Error> {
    parse_skeleton_file_at(src, DVec2::ZERO)
}

/// Whether the file at `path` is TOML with a `[skeleton]` table (a skeleton file, or a script
/// or chain file holding one); false if it cannot be read or parsed.
pub fn has_skeleton_table(path: &Path) -> bool {
    read_input(path, "file").ok().is_some_and(|t| {
        toml::from_str::<toml::Table>(&t).is_ok() && super::kind_of(&t).has_skeleton()
    })
}

/// What the window opens from a skeleton file or script: the skeleton, its solver settings,
/// and the script's canvas size when it has `[canvas]`.
pub type WindowSkeleton = (Skeleton, SolverSettings, Option<(u32, u32)>);

/// The skeleton and solver settings of a skeleton file, or of a script with `[skeleton]` (its
/// paths are not used), for the window, and the script's canvas size when it has `[canvas]`;
/// a missing `base` is `default_base`.
pub fn read_skeleton_anywhere(path: &Path, default_base: DVec2) -> Result<WindowSkeleton, Error> {
    let text = read_input(path, "skeleton file")?;
    let src = Source { path, text: &text };
    if matches!(super::kind_of(&text), super::FileKind::Script { .. }) {
        let script = super::parse_script(&src)?;
        let has_canvas =
            toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.contains_key("canvas"));
        let canvas = has_canvas.then_some((script.canvas.width, script.canvas.height));
        // The file's tables, not the body's shape: a `[chain]` script is not a skeleton file
        // (a one-branch `[skeleton]` is).
        if toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.contains_key("skeleton")) {
            Ok((script.body, script.solver, canvas))
        } else {
            Err(Error::Setting {
                origin: None,
                message: format!("{}: the script has no [skeleton]", path.display()),
            })
        }
    } else {
        let (sk, solver) = parse_skeleton_file_at(&src, default_base)?;
        Ok((sk, solver, None))
    }
}

fn parse_skeleton_file_at(
    src: &Source,
    default_base: DVec2,
) -> Result<(Skeleton, SolverSettings), Error> {
    let file: SkeletonFile = src.deserialize(src.text)?;
    let Some(sk) = &file.skeleton else {
        return Err(Error::Setting {
            origin: None,
            message: format!(
                "{}: no [skeleton] table (a skeleton file has [skeleton] and [[skeleton.bone]] tables)",
                src.path.display()
            ),
        });
    };
    let mut skeleton = sk
        .get_ref()
        .build(src, "skeleton", sk.span(), default_base)?;
    let line_of = |k| crate::settings::header_line(src.text, "obstacle", k);
    let given = file.obstacle;
    let obstacles = crate::settings::obstacle_list(src, given.as_ref(), "obstacle", &line_of)?;
    skeleton.set_obstacles(obstacles);
    Ok((skeleton, file.solver.settings(src, "solver")?))
}

/// Reads and parses a skeleton file from disk.
pub fn read_skeleton_file(path: &Path) -> Result<(Skeleton, SolverSettings), Error> {
    let text = read_input(path, "skeleton file")?;
    parse_skeleton_file(&Source { path, text: &text })
}

pub use super::targets::{SkeletonTargets, parse_skeleton_targets, read_skeleton_targets};

/// Degrees in radians, reduced exactly by 360 first (any finite size; a non-finite value
/// stays so, for the check that names it).
fn reduced_radians(deg: f64) -> f64 {
    if deg.is_finite() {
        (deg % 360.0).to_radians()
    } else {
        deg
    }
}
