//! A script's text turned into a [`Script`]: its tables as written, their checks with the
//! file, line and field of every error.

use std::path::Path;

use glam::DVec2;
use serde::Deserialize;
use toml::Spanned;

mod path;

use super::*;
use crate::error::{Error, Num};
use crate::limits::{MAX_COORD, MAX_SIDE};
use crate::settings::{Numbers, Origin, RawChain, RawSolver, Source, header_line, obstacle_list};
use crate::style::{Rgb, Style};
use path::parse_path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScript<P> {
    #[serde(default)]
    canvas: RawCanvas,
    chain: Option<Spanned<RawChain>>,
    skeleton: Option<Spanned<RawSkeleton>>,
    #[serde(default)]
    solver: RawSolver,
    #[serde(default)]
    style: RawStyle,
    /// `[path]` (`P` one table) or `[[path]]` (`P` a list of them): which one is read is
    /// decided before, from the file's shape (the TOML crate's spans do not survive serde's
    /// untagged enums).
    path: Option<P>,
    /// A skeleton script's active effector from a frame on: `[[frame, "name"], ...]` (`""`:
    /// none), as recordings write it.
    active: Option<Spanned<Vec<(u64, String)>>>,
    /// The circles and walls no bone enters (at frame 0, in a recording): `[[obstacle]]`
    /// tables, read from the TOML value.
    obstacle: Option<toml::Value>,
    /// A recording's obstacles from a frame on: `[[obstacles_at]]` tables, each a `frame` and
    /// its `[[obstacles_at.obstacle]]` tables, the whole set from that frame.
    obstacles_at: Option<toml::Value>,
}

impl<P> RawScript<P> {
    /// The paths apart from the rest.
    fn split(
        self,
        paths: impl FnOnce(Option<P>) -> Vec<Spanned<RawPath>>,
    ) -> (RawScript<()>, Vec<Spanned<RawPath>>) {
        let list = paths(self.path);
        (
            RawScript {
                canvas: self.canvas,
                chain: self.chain,
                skeleton: self.skeleton,
                solver: self.solver,
                style: self.style,
                path: None,
                active: self.active,
                obstacle: self.obstacle,
                obstacles_at: self.obstacles_at,
            },
            list,
        )
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawCanvas {
    width: Option<Spanned<i64>>,
    height: Option<Spanned<i64>>,
    background: Option<Spanned<String>>,
    fps: Option<Spanned<f64>>,
    timeline: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawStyle {
    hud: Option<bool>,
    plot: Option<bool>,
    reach: Option<bool>,
    limits: Option<bool>,
    ghosts: Option<bool>,
    explain: Option<bool>,
    landscape: Option<bool>,
    manipulability: Option<bool>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPath {
    /// The effector this path moves (a skeleton's; a chain's one path names none).
    effector: Option<Spanned<String>>,
    // keyframes
    /// `[t, x, y]` or `[t, x, y, angle]` each (counted in `path.rs`).
    points: Option<Spanned<Vec<Vec<f64>>>>,
    interpolation: Option<Spanned<String>>,
    // shapes
    shape: Option<Spanned<String>>,
    center: Option<Spanned<Numbers<2>>>,
    radius: Option<Spanned<f64>>,
    radii: Option<Spanned<Numbers<2>>>,
    frequencies: Option<Spanned<Numbers<2>>>,
    phase: Option<Spanned<f64>>,
    from: Option<Spanned<Numbers<2>>>,
    to: Option<Spanned<Numbers<2>>>,
    duration: Option<Spanned<f64>>,
    loops: Option<Spanned<f64>>,
    // samples (read ahead compactly, see `samples.rs`; what is left here is blanked)
    samples: Option<Spanned<Vec<Vec<f64>>>>,
}

impl RawPath {
    /// Every field given, with its name and where it starts.
    fn given(&self) -> Vec<(&'static str, usize)> {
        fn at<T>(v: &Option<Spanned<T>>) -> Option<usize> {
            v.as_ref().map(|s| s.span().start)
        }
        [
            ("points", at(&self.points)),
            ("interpolation", at(&self.interpolation)),
            ("shape", at(&self.shape)),
            ("center", at(&self.center)),
            ("radius", at(&self.radius)),
            ("radii", at(&self.radii)),
            ("frequencies", at(&self.frequencies)),
            ("phase", at(&self.phase)),
            ("from", at(&self.from)),
            ("to", at(&self.to)),
            ("duration", at(&self.duration)),
            ("loops", at(&self.loops)),
            ("samples", at(&self.samples)),
        ]
        .into_iter()
        .filter_map(|(name, at)| at.map(|a| (name, a)))
        .collect()
    }
}

pub(super) struct Ctx<'a> {
    src: &'a Source<'a>,
    /// The `[path]` table's samples and their angles, read ahead (the TOML crate saw an
    /// empty list).
    samples: Option<(Vec<DVec2>, Vec<f64>)>,
}

impl Ctx<'_> {
    fn origin<T>(&self, s: &Spanned<T>, key: &str) -> Origin {
        self.src.origin(s.span(), key)
    }

    fn err<T>(&self, s: &Spanned<T>, key: &str, msg: impl Into<String>) -> Error {
        Error::at(&self.origin(s, key), msg)
    }

    fn finite(&self, s: &Spanned<f64>, key: &str) -> Result<f64, Error> {
        let v = *s.get_ref();
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(s, key, format!("must be a finite number (got {})", Num(v))))
        }
    }

    fn positive(&self, s: &Spanned<f64>, key: &str) -> Result<f64, Error> {
        let v = self.finite(s, key)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(s, key, format!("must be > 0 (got {})", Num(v))))
        }
    }

    /// A point or a pair of pixel sizes: two finite numbers, at most 1e12 in magnitude.
    fn point(&self, s: &Spanned<Numbers<2>>, key: &str) -> Result<DVec2, Error> {
        let Numbers([x, y]) = *s.get_ref();
        if !(x.is_finite() && y.is_finite()) {
            return Err(self.err(
                s,
                key,
                format!("must be two finite numbers (got [{}, {}])", Num(x), Num(y)),
            ));
        }
        if x.abs().max(y.abs()) > MAX_COORD {
            return Err(self.err(
                s,
                key,
                format!(
                    "must be at most {} pixels in magnitude (got [{}, {}])",
                    Num(MAX_COORD),
                    Num(x),
                    Num(y)
                ),
            ));
        }
        Ok(DVec2::new(x, y))
    }

    /// A length in pixels: finite, > 0, at most 1e12.
    fn length(&self, s: &Spanned<f64>, key: &str) -> Result<f64, Error> {
        let v = self.positive(s, key)?;
        if v > MAX_COORD {
            return Err(self.err(
                s,
                key,
                format!("must be at most {} pixels (got {})", Num(MAX_COORD), Num(v)),
            ));
        }
        Ok(v)
    }

    fn need<'b, T>(
        &self,
        v: &'b Option<Spanned<T>>,
        path: &Spanned<RawPath>,
        key: &str,
        what: &str,
    ) -> Result<&'b Spanned<T>, Error> {
        v.as_ref()
            .ok_or_else(|| self.err(path, "path", format!("{what} needs `{key}`")))
    }
}

/// Parses a script's text; `src.path` names the file in errors.
pub fn parse_script(src: &Source) -> Result<Script, Error> {
    let (text, mut found) = samples::extract(src.text)
        .map_err(|m| Error::at(&src.origin(m.at..m.at, "path.samples"), m.message))?;
    // `[[path]]` tables make `path` a list.
    let many = toml::from_str::<toml::Table>(&text)
        .ok()
        .is_some_and(|t| matches!(t.get("path"), Some(toml::Value::Array(_))));
    let (raw, paths) = if many {
        src.deserialize::<RawScript<Vec<Spanned<RawPath>>>>(&text)?
            .split(|p| p.unwrap_or_default())
    } else {
        src.deserialize::<RawScript<Spanned<RawPath>>>(&text)?
            .split(|p| p.into_iter().collect())
    };
    drop(text);
    let cx = Ctx { src, samples: None };
    let mut canvas = Canvas::default();
    if let Some(w) = &raw.canvas.width {
        canvas.width = dimension(&cx, w, "canvas.width")?;
    }
    if let Some(h) = &raw.canvas.height {
        canvas.height = dimension(&cx, h, "canvas.height")?;
    }
    if let Some(b) = &raw.canvas.background {
        canvas.background = Rgb::parse(b.get_ref()).ok_or_else(|| {
            cx.err(
                b,
                "canvas.background",
                format!("expected a colour like \"#1c1e26\", got {:?}", b.get_ref()),
            )
        })?;
    }
    if let Some(f) = &raw.canvas.fps {
        let v = cx.positive(f, "canvas.fps")?;
        if v > 1000.0 {
            return Err(cx.err(f, "canvas.fps", format!("must be at most 1000 (got {v})")));
        }
        canvas.fps = v;
    }
    if let Some(t) = &raw.canvas.timeline {
        canvas.timeline = match t.get_ref().as_str() {
            "solves" => Timeline::Solves,
            "iterations" => Timeline::Iterations,
            other => {
                return Err(cx.err(
                    t,
                    "canvas.timeline",
                    format!("expected \"solves\" or \"iterations\", got {other:?}"),
                ));
            }
        };
    }
    let mut style = Style {
        background: canvas.background,
        ..Style::default()
    };
    let rs = &raw.style;
    style.hud = rs.hud.unwrap_or(style.hud);
    style.plot = rs.plot.unwrap_or(style.plot);
    style.reach = rs.reach.unwrap_or(style.reach);
    style.limits = rs.limits.unwrap_or(style.limits);
    style.ghosts = rs.ghosts.unwrap_or(style.ghosts);
    style.explain = rs.explain.unwrap_or(style.explain);
    style.landscape = rs.landscape.unwrap_or(style.landscape);
    style.manipulability = rs.manipulability.unwrap_or(style.manipulability);

    let solver = raw.solver.settings(src, "solver")?;
    solver.params()?;
    if paths.is_empty() {
        return Err(Error::Setting {
            origin: None,
            message: format!(
                "{}: missing [path] (keyframes `points`, a `shape`, or per-frame `samples`; a skeleton's [[path]] tables name their `effector`)",
                src.path.display()
            ),
        });
    }
    // The samples read ahead, by the index of their [path] table.
    type ReadAhead = Vec<Option<(Vec<DVec2>, Vec<f64>)>>;
    let mut samples_of: ReadAhead = vec![None; paths.len()];
    for f in found.drain(..) {
        if let Some(slot) = samples_of.get_mut(f.table) {
            *slot = Some((f.samples, f.angles));
        }
    }
    let ctx = |k: usize, samples_of: &mut ReadAhead| Ctx {
        src,
        samples: samples_of.get_mut(k).and_then(Option::take),
    };

    if let Some(sk) = &raw.skeleton {
        if let Some(c) = &raw.chain {
            return Err(Error::at(
                &src.origin(c.span(), "chain"),
                "a script has [chain] or [skeleton], not both",
            ));
        }
        let canvas_centre = DVec2::new(canvas.width as f64 / 2.0, canvas.height as f64 / 2.0);
        let mut skeleton = sk
            .get_ref()
            .build(src, "skeleton", sk.span(), canvas_centre)?;
        skeleton.set_obstacles(script_obstacles(src, raw.obstacle.as_ref())?);
        let obstacles = obstacle_changes(src, raw.obstacles_at.as_ref())?;
        let mut per: Vec<Option<TargetPath>> = vec![None; skeleton.effectors().len()];
        let many = paths.len() > 1;
        for (k, p) in paths.iter().enumerate() {
            let key = if many {
                format!("path[{k}]")
            } else {
                "path".to_string()
            };
            let e = match &p.get_ref().effector {
                Some(name) => skeleton.effector_index(name.get_ref()).ok_or_else(|| {
                    Error::at(
                        &src.origin(name.span(), &format!("{key}.effector")),
                        format!(
                            "{:?} is no effector (the effectors: {})",
                            name.get_ref(),
                            crate::model::name_list(&skeleton.effector_names())
                        ),
                    )
                })?,
                None if skeleton.effectors().len() == 1 && !many => 0,
                None => {
                    return Err(Error::at(
                        &src.origin(p.span(), &key),
                        format!(
                            "name the effector this path moves (`effector = \"...\"`; the effectors: {})",
                            crate::model::name_list(&skeleton.effector_names())
                        ),
                    ));
                }
            };
            if per[e].is_some() {
                let at = p.get_ref().effector.as_ref().map_or(p.span(), |n| n.span());
                return Err(Error::at(
                    &src.origin(at, &format!("{key}.effector")),
                    format!("two paths for effector {}", skeleton.effectors()[e].name),
                ));
            }
            per[e] = Some(parse_path(ctx(k, &mut samples_of), p)?);
        }
        if per.iter().all(Option::is_none) {
            return Err(Error::Setting {
                origin: None,
                message: format!("{}: no path", src.path.display()),
            });
        }
        let active = match &raw.active {
            Some(a) => active_changes(src, a, &skeleton)?,
            None => Vec::new(),
        };
        return Ok(Script {
            canvas,
            body: skeleton,
            solver,
            style,
            paths: per,
            active,
            obstacles,
            file: src.path.to_path_buf(),
        });
    }

    if let Some(a) = &raw.active {
        return Err(Error::at(
            &src.origin(a.span(), "active"),
            "a chain has one effector; `active` names one of a [skeleton]'s",
        ));
    }
    let chain = raw
        .chain
        .map(|c| c.into_inner().settings(src, "chain"))
        .unwrap_or_default();
    // Build the chain now, so a bad script fails before any rendering.
    let mut body = chain.build()?;
    body.set_obstacles(script_obstacles(src, raw.obstacle.as_ref())?);
    let obstacles = obstacle_changes(src, raw.obstacles_at.as_ref())?;
    if paths.len() > 1 {
        return Err(Error::at(
            &src.origin(paths[1].span(), "path[1]"),
            "a chain has one effector: give one [path] (several [[path]] tables are for a [skeleton])",
        ));
    }
    if let Some(e) = &paths[0].get_ref().effector {
        return Err(Error::at(
            &src.origin(e.span(), "path.effector"),
            "a chain's path names no effector (effectors belong to a [skeleton])",
        ));
    }
    let path = parse_path(ctx(0, &mut samples_of), &paths[0])?;
    if let TargetPath::Samples(v, _) = &path
        && let Some(k) = v.iter().position(|p| samples::is_free(*p))
    {
        return Err(Error::at(
            &src.origin(paths[0].span(), "path.samples"),
            format!(
                "sample {k} is [] (no target): only a skeleton's effector may be free in a frame"
            ),
        ));
    }
    Ok(Script {
        canvas,
        body,
        solver,
        style,
        paths: vec![Some(path)],
        active: Vec::new(),
        obstacles,
        file: src.path.to_path_buf(),
    })
}

/// A script's `[[obstacle]]` tables.
fn script_obstacles(
    src: &Source,
    value: Option<&toml::Value>,
) -> Result<Vec<crate::model::Obstacle>, Error> {
    let line_of = |k| header_line(src.text, "obstacle", k);
    obstacle_list(src, value, "obstacle", &line_of)
}

/// A recording's `[[obstacles_at]]`: frames increasing, each set checked.
fn obstacle_changes(
    src: &Source,
    value: Option<&toml::Value>,
) -> Result<Vec<(u64, Vec<crate::model::Obstacle>)>, Error> {
    let Some(value) = value else {
        return Ok(Vec::new());
    };
    let bad = |k: usize, m: &str| {
        let line = header_line(src.text, "obstacles_at", k)
            .map(|l| format!(":{l}"))
            .unwrap_or_default();
        Error::Setting {
            origin: None,
            message: format!("{}{line}: obstacles_at[{k}]: {m}", src.path.display()),
        }
    };
    let list = value.as_array().map(Vec::as_slice).unwrap_or_default();
    if value.as_array().is_none() {
        return Err(bad(0, "expected [[obstacles_at]] tables"));
    }
    let mut out: Vec<(u64, Vec<crate::model::Obstacle>)> = Vec::with_capacity(list.len());
    for (k, at) in list.iter().enumerate() {
        let table = at.as_table().ok_or_else(|| bad(k, "expected a table"))?;
        if let Some(other) = table.keys().find(|f| *f != "frame" && *f != "obstacle") {
            return Err(bad(
                k,
                &format!("unknown field `{other}` (expected frame and obstacle)"),
            ));
        }
        let frame = table
            .get("frame")
            .and_then(toml::Value::as_integer)
            .and_then(|f| u64::try_from(f).ok())
            .ok_or_else(|| bad(k, "frame: expected a whole number >= 0"))?;
        if out.last().is_some_and(|l| l.0 >= frame) {
            return Err(bad(
                k,
                &format!("frame {frame} is not after the one before: frames must increase"),
            ));
        }
        let line = header_line(src.text, "obstacles_at", k);
        let key = format!("obstacles_at[{k}].obstacle");
        let set = obstacle_list(src, table.get("obstacle"), &key, &|_| line)?;
        out.push((frame, set));
    }
    Ok(out)
}

fn dimension(cx: &Ctx, s: &Spanned<i64>, key: &str) -> Result<u32, Error> {
    let v = *s.get_ref();
    if (1..=i64::from(MAX_SIDE)).contains(&v) {
        Ok(v as u32)
    } else {
        Err(cx.err(
            s,
            key,
            format!("must be between 1 and {MAX_SIDE} pixels (got {v})"),
        ))
    }
}

/// Reads and parses a script file; a missing file names its path.
pub fn read_script(path: &Path) -> Result<Script, Error> {
    let text = crate::settings::read_input(path, "script")?;
    parse_script(&Source { path, text: &text })
}

/// `active = [[frame, "name"], ...]` as changes (frame, effector index in
/// [`crate::Skeleton::effectors`] order, `None` for `""`), frames strictly increasing.
fn active_changes(
    src: &Source,
    raw: &Spanned<Vec<(u64, String)>>,
    skeleton: &crate::model::Skeleton,
) -> Result<Vec<(u64, Option<usize>)>, Error> {
    let mut out: Vec<(u64, Option<usize>)> = Vec::with_capacity(raw.get_ref().len());
    for (k, (frame, name)) in raw.get_ref().iter().enumerate() {
        let bad = |m: String| Error::at(&src.origin(raw.span(), &format!("active[{k}]")), m);
        if out.last().is_some_and(|(f, _)| f >= frame) {
            return Err(bad(format!(
                "frames must increase (frame {frame} after {})",
                out.last().map_or(0, |l| l.0)
            )));
        }
        let e = match name.as_str() {
            "" => None,
            n => Some(skeleton.effector_index(n).ok_or_else(|| {
                bad(format!(
                    "{n:?} is no effector (the effectors: {})",
                    crate::model::name_list(&skeleton.effector_names())
                ))
            })?),
        };
        out.push((*frame, e));
    }
    Ok(out)
}
