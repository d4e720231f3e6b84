//! Chain and solver settings as users give them: in degrees, from command-line flags or from the
//! `[chain]` and `[solver]` tables of a TOML file. Every value remembers where it came from, so a
//! bad one is reported as `--lengths: ...` or `arm.toml:4:11: chain.lengths: ...`.
//!
//! Flags override a file field by field. Settings that contradict each other (three lengths for
//! five segments) are an error, never a silent choice.

use std::fmt;
use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::Deserialize;
use toml::Spanned;

use crate::error::{Error, Num};
use crate::limits::{MAX_INPUT_BYTES, MAX_SEGMENTS};
use crate::model::{Chain, Joint, Limits};
use crate::solve::{GradientMode, LimitMode, SolveParams, SolverKind};

/// Segments in the default chain.
pub const DEFAULT_SEGMENTS: usize = 5;
/// Length of each default segment, pixels.
pub const DEFAULT_LENGTH: f64 = 100.0;

/// Where a setting came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// A command-line flag, spelled as typed (`--lengths`).
    Flag(&'static str),
    /// A field of a file.
    File {
        /// The file.
        path: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column, from 1.
        column: usize,
        /// The dotted key (`chain.lengths`).
        key: String,
    },
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Flag(name) => write!(f, "{name}"),
            Origin::File {
                path,
                line,
                column,
                key,
            } => write!(f, "{}:{line}:{column}: {key}", path.display()),
        }
    }
}

/// A value and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Val<T> {
    /// The value.
    pub value: T,
    /// Where it was given.
    pub origin: Origin,
}

impl<T> Val<T> {
    /// A value given by a flag.
    pub fn flag(value: T, name: &'static str) -> Self {
        Self {
            value,
            origin: Origin::Flag(name),
        }
    }
}

/// Per-joint limits as given: one entry for all joints, or one per joint (`None`: free).
pub type LimitList = Vec<Option<(f64, f64)>>;

/// The chain as the user described it, before validation. Degrees and pixels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChainSettings {
    /// Number of segments.
    pub segments: Option<Val<usize>>,
    /// One length for every segment.
    pub length: Option<Val<f64>>,
    /// A length per segment.
    pub lengths: Option<Val<Vec<f64>>>,
    /// The base point.
    pub base: Option<Val<DVec2>>,
    /// Start angles, degrees, relative to the parent.
    pub angles: Option<Val<Vec<f64>>>,
    /// Start angles in radians, taken bit for bit (recordings write these so that a replay
    /// starts from exactly the recorded pose; degrees would round).
    pub angles_rad: Option<Val<Vec<f64>>>,
    /// Limits in degrees: one pair for all, or one per joint.
    pub limits: Option<Val<LimitList>>,
    /// Limits in radians, taken bit for bit (recordings write these, as `angles_rad`).
    pub limits_rad: Option<Val<LimitList>>,
    /// Stiffness: one for all, or one per joint.
    pub stiffness: Option<Val<Vec<f64>>>,
}

/// The solver as the user described it. Degrees for the probe, pixels for the tolerance.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolverSettings {
    /// Which solver.
    pub solver: Option<Val<SolverKind>>,
    /// Step rule of the gradient solver.
    pub mode: Option<Val<GradientMode>>,
    /// `d`, pixels.
    pub tolerance: Option<Val<f64>>,
    /// `g`, degrees.
    pub probe: Option<Val<f64>>,
    /// Most iterations per solve.
    pub max_iterations: Option<Val<usize>>,
    /// Hard or soft limits.
    pub limit_mode: Option<Val<LimitMode>>,
    /// Every solver at once on the same target (the window and `render`; `solve` ignores it).
    pub compare: Option<Val<bool>>,
}

fn overlay<T>(base: &mut Option<T>, top: Option<T>) {
    if top.is_some() {
        *base = top;
    }
}

impl ChainSettings {
    /// `self` with every field that `top` sets replaced by `top`'s. Setting `length` drops a
    /// `lengths` from below and the other way round (a flag overrides a file's choice).
    pub fn overlaid(mut self, top: ChainSettings) -> Self {
        if top.length.is_some() {
            self.lengths = None;
        }
        if top.lengths.is_some() {
            self.length = None;
        }
        if top.angles.is_some() {
            self.angles_rad = None;
        }
        if top.angles_rad.is_some() {
            self.angles = None;
        }
        if top.limits.is_some() {
            self.limits_rad = None;
        }
        if top.limits_rad.is_some() {
            self.limits = None;
        }
        overlay(&mut self.segments, top.segments);
        overlay(&mut self.length, top.length);
        overlay(&mut self.lengths, top.lengths);
        overlay(&mut self.base, top.base);
        overlay(&mut self.angles, top.angles);
        overlay(&mut self.angles_rad, top.angles_rad);
        overlay(&mut self.limits, top.limits);
        overlay(&mut self.limits_rad, top.limits_rad);
        overlay(&mut self.stiffness, top.stiffness);
        self
    }

    /// The number of segments these settings describe: explicit (`segments`), or the length of
    /// a per-joint `lengths` or `angles` list, or the default. Per-joint `limits` and
    /// `stiffness` lists never set the count; they must agree with it (one entry means every
    /// joint).
    pub fn segment_count(&self) -> Result<usize, Error> {
        if let (Some(a), Some(b)) = (&self.length, &self.lengths) {
            return Err(Error::at(
                &b.origin,
                format!("contradicts the single length given at {}", a.origin),
            ));
        }
        if let (Some(a), Some(b)) = (&self.limits, &self.limits_rad) {
            return Err(Error::at(
                &b.origin,
                format!(
                    "give limits or limits_rad, not both (limits at {})",
                    a.origin
                ),
            ));
        }
        if let (Some(a), Some(b)) = (&self.angles, &self.angles_rad) {
            return Err(Error::at(
                &b.origin,
                format!(
                    "give angles or angles_rad, not both (angles at {})",
                    a.origin
                ),
            ));
        }
        let mut n: Option<(usize, Origin)> =
            self.segments.as_ref().map(|s| (s.value, s.origin.clone()));
        let mut check = |len: usize, origin: &Origin, what: &str| match &n {
            Some((count, o)) if *count != len => Err(Error::at(
                origin,
                format!("{len} {what} given, but {count} segments at {o}"),
            )),
            Some(_) => Ok(()),
            None => {
                n = Some((len, origin.clone()));
                Ok(())
            }
        };
        if let Some(l) = &self.lengths {
            check(l.value.len(), &l.origin, "lengths")?;
        }
        if let Some(a) = &self.angles {
            check(a.value.len(), &a.origin, "angles")?;
        }
        if let Some(a) = &self.angles_rad {
            check(a.value.len(), &a.origin, "angles")?;
        }
        let (count, origin) = match &n {
            Some((c, o)) => (*c, Some(o.clone())),
            None => (DEFAULT_SEGMENTS, None),
        };
        if count == 0 {
            return Err(Error::Setting {
                origin,
                message: "a chain needs at least one segment (got 0)".into(),
            });
        }
        if count > MAX_SEGMENTS {
            return Err(Error::Setting {
                origin,
                message: format!("a chain has at most {MAX_SEGMENTS} segments (got {count})"),
            });
        }
        let per_joint = |len: usize, origin: &Origin, what: &str| {
            if len == 1 || len == count {
                return Ok(());
            }
            let from = match &n {
                Some((_, o)) => format!("at {o}"),
                None => "by default".into(),
            };
            Err(Error::at(
                origin,
                format!(
                    "{len} {what} given, but the chain has {count} segments ({from}); give one for every joint or one per joint"
                ),
            ))
        };
        if let Some(l) = self.limits.as_ref().or(self.limits_rad.as_ref()) {
            per_joint(l.value.len(), &l.origin, "limits")?;
        }
        if let Some(s) = &self.stiffness {
            per_joint(s.value.len(), &s.origin, "stiffness values")?;
        }
        Ok(count)
    }

    /// Validates and builds the chain. The checks are [`Chain::new`]'s own; an error is
    /// reported at the flag or file field that gave the value at fault.
    pub fn build(&self) -> Result<Chain, Error> {
        let n = self.segment_count()?;
        let base = self.base.as_ref().map(|b| b.value).unwrap_or(DVec2::ZERO);
        let per_joint = |list: &Vec<f64>, i: usize| if list.len() == 1 { list[0] } else { list[i] };
        let mut joints = Vec::with_capacity(n);
        for i in 0..n {
            let length = match (&self.lengths, &self.length) {
                (Some(l), _) => l.value[i],
                (None, Some(l)) => l.value,
                (None, None) => DEFAULT_LENGTH,
            };
            let mut joint = Joint::new(length, 0.0);
            if let Some(a) = &self.angles {
                let deg = a.value[i];
                // Exact: the remainder of a double by 360 is exact, so any finite angle in
                // degrees keeps its direction (a non-finite one stays so, for the check).
                joint.angle = if deg.is_finite() {
                    (deg % 360.0).to_radians()
                } else {
                    deg
                };
            }
            if let Some(a) = &self.angles_rad {
                joint.angle = a.value[i];
            }
            let limits = (self.limits.as_ref().map(|l| (l, false)))
                .or(self.limits_rad.as_ref().map(|l| (l, true)));
            if let Some((l, in_radians)) = limits {
                let entry = if l.value.len() == 1 {
                    l.value[0]
                } else {
                    l.value[i]
                };
                if let Some((min, max)) = entry {
                    let made = if in_radians {
                        Limits::new(min, max)
                    } else {
                        Limits::from_degrees(min, max)
                    };
                    joint.limits =
                        Some(made.map_err(|e| Error::at(&l.origin, e.at_index(i).to_string()))?);
                }
            }
            if let Some(s) = &self.stiffness {
                joint.stiffness = per_joint(&s.value, i);
            }
            joints.push(joint);
        }
        Chain::from_joints(base, joints).map_err(|e| {
            let origin = match &e {
                Error::BadLength { .. } => self
                    .lengths
                    .as_ref()
                    .map(|l| &l.origin)
                    .or(self.length.as_ref().map(|l| &l.origin)),
                Error::TooLarge { what, .. } if what.starts_with("the reach") => self
                    .lengths
                    .as_ref()
                    .map(|l| &l.origin)
                    .or(self.length.as_ref().map(|l| &l.origin)),
                Error::BadStiffness { .. } => self.stiffness.as_ref().map(|s| &s.origin),
                Error::BadLimits { .. } => self
                    .limits
                    .as_ref()
                    .or(self.limits_rad.as_ref())
                    .map(|l| &l.origin),
                Error::NonFinite { what } | Error::TooLarge { what, .. }
                    if what.starts_with("angle") =>
                {
                    self.angles
                        .as_ref()
                        .map(|a| &a.origin)
                        .or(self.angles_rad.as_ref().map(|a| &a.origin))
                }
                Error::NonFinite { .. } | Error::TooLarge { .. } => {
                    self.base.as_ref().map(|b| &b.origin)
                }
                _ => None,
            };
            Error::Setting {
                origin: origin.cloned(),
                message: e.to_string(),
            }
        })
    }
}

impl SolverSettings {
    /// `self` with every field that `top` sets replaced by `top`'s.
    pub fn overlaid(mut self, top: SolverSettings) -> Self {
        overlay(&mut self.solver, top.solver);
        overlay(&mut self.mode, top.mode);
        overlay(&mut self.tolerance, top.tolerance);
        overlay(&mut self.probe, top.probe);
        overlay(&mut self.max_iterations, top.max_iterations);
        overlay(&mut self.limit_mode, top.limit_mode);
        overlay(&mut self.compare, top.compare);
        self
    }

    /// Whether every solver runs side by side.
    pub fn compare(&self) -> bool {
        self.compare.as_ref().is_some_and(|c| c.value)
    }

    /// The solver kind (default: gradient).
    pub fn kind(&self) -> SolverKind {
        self.solver.as_ref().map(|s| s.value).unwrap_or_default()
    }

    /// Validated parameters (internal units: pixels, radians).
    pub fn params(&self) -> Result<SolveParams, Error> {
        let mut p = SolveParams::default();
        if let Some(t) = &self.tolerance {
            p.tolerance = t.value;
        }
        if let Some(g) = &self.probe {
            p.probe = g.value.to_radians();
        }
        if let Some(m) = &self.max_iterations {
            p.max_iterations = m.value;
        }
        // The checks are SolveParams' own; the message names where the value was given, and
        // the value as given (a probe of 5e-324 degrees is 0 in radians).
        p.validate().map_err(|e| match e {
            Error::BadParam {
                name,
                reason,
                value,
            } => match name {
                "tolerance" => self
                    .tolerance
                    .as_ref()
                    .map(|t| (&t.origin, Num(t.value).to_string())),
                "probe" => self
                    .probe
                    .as_ref()
                    .map(|g| (&g.origin, Num(g.value).to_string())),
                _ => self
                    .max_iterations
                    .as_ref()
                    .map(|m| (&m.origin, m.value.to_string())),
            }
            .map(|(origin, given)| Error::at(origin, format!("{name} {reason} (got {given})")))
            // Only a value that was given can be out of range; keep the error if not.
            .unwrap_or(Error::BadParam {
                name,
                reason,
                value,
            }),
            e => e,
        })?;
        if let Some(m) = &self.mode {
            p.mode = m.value;
        }
        if let Some(l) = &self.limit_mode {
            p.limits = l.value;
        }
        Ok(p)
    }
}

// ---------------------------------------------------------------------------------------------
// Files.

/// `[chain]` as written in a file.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawChain {
    segments: Option<Spanned<usize>>,
    length: Option<Spanned<f64>>,
    lengths: Option<Spanned<Vec<f64>>>,
    base: Option<Spanned<Numbers<2>>>,
    angles: Option<Spanned<Vec<f64>>>,
    angles_rad: Option<Spanned<Vec<f64>>>,
    limits: Option<Spanned<RawLimits>>,
    limits_rad: Option<Spanned<RawLimits>>,
    stiffness: Option<Spanned<OneOrMany>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected [min, max] in degrees for every joint, or a list with [min, max] or \"none\" per joint"
)]
enum RawLimits {
    One(Numbers<2>),
    Many(Vec<RawLimit>),
}

#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "expected [min, max] in degrees or \"none\"")]
enum RawLimit {
    Range(Numbers<2>),
    Free(FreeWord),
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum FreeWord {
    None,
}

#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected a number for every joint, or a list of numbers, one per joint"
)]
enum OneOrMany {
    One(f64),
    Many(Vec<f64>),
}

/// `[solver]` as written in a file.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSolver {
    solver: Option<Spanned<String>>,
    mode: Option<Spanned<String>>,
    tolerance: Option<Spanned<f64>>,
    probe: Option<Spanned<f64>>,
    max_iterations: Option<Spanned<usize>>,
    limits: Option<Spanned<String>>,
    compare: Option<Spanned<bool>>,
}

/// A file's text, to turn byte offsets into line and column.
#[derive(Debug, Clone)]
pub struct Source<'a> {
    /// The file's path as the user gave it.
    pub path: &'a Path,
    /// Its contents.
    pub text: &'a str,
}

impl Source<'_> {
    /// Line and column (from 1) of byte `offset`.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    }

    /// The origin of a spanned value at `key`.
    pub fn origin(&self, span: std::ops::Range<usize>, key: &str) -> Origin {
        let (line, column) = self.line_col(span.start);
        Origin::File {
            path: self.path.to_path_buf(),
            line,
            column,
            key: key.to_string(),
        }
    }

    /// A TOML syntax or type error, with its line and column, the dotted field it is in
    /// (when known) and the message in plain words.
    pub fn toml_error(&self, e: &toml::de::Error, field: Option<&str>) -> Error {
        let (line, column) = e.span().map(|s| self.line_col(s.start)).unwrap_or((1, 1));
        let field = field.map(|f| format!("{f}: ")).unwrap_or_default();
        Error::Setting {
            origin: None,
            message: format!(
                "{}:{line}:{column}: {field}{}",
                self.path.display(),
                plain_words(e.message().trim())
            ),
        }
    }

    /// Deserializes `text` (this file's text, or a copy of the same length with parts
    /// blanked) as TOML. Every error names file:line:col and the dotted field.
    pub(crate) fn deserialize<'de, T: Deserialize<'de>>(&self, text: &'de str) -> Result<T, Error> {
        let de = toml::de::Deserializer::parse(text).map_err(|e| self.toml_error(&e, None))?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let field = field_path(e.path());
            self.toml_error(e.inner(), (!field.is_empty()).then_some(field.as_str()))
        })
    }
}

/// The dotted field of a deserialization path (`chain.limits[2]`), leaving out the inner
/// parts of `toml::Spanned`.
fn field_path(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Map { key } if key.starts_with("$__") => {}
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Unknown => {}
        }
    }
    out
}

/// serde's messages speak Rust (`expected usize`, `a sequence`); say it in a user's words.
fn plain_words(message: &str) -> String {
    let mut m = message.to_string();
    for (rust, words) in [
        ("expected usize", "expected a whole number >= 0"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected u16", "expected a whole number >= 0"),
        ("expected u8", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
        ("expected i32", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected a sequence", "expected a list"),
        ("invalid type: sequence", "invalid type: list"),
        ("invalid type: map", "invalid type: table"),
        ("invalid type: floating point", "invalid type: number"),
        ("invalid type: integer", "invalid type: whole number"),
        ("invalid value: integer", "invalid value: whole number"),
        ("expected struct", "expected a table"),
    ] {
        m = m.replace(rust, words);
    }
    m
}

/// Exactly `N` numbers written as a TOML array (`[x, y]`, `[t, x, y]`). serde's fixed-size
/// arrays read the first `N` and drop the rest silently; this says how many there were.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Numbers<const N: usize>(pub [f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Numbers<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Exactly<const N: usize>;
        impl<'de, const N: usize> serde::de::Visitor<'de> for Exactly<N> {
            type Value = Numbers<N>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a list of {N} numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut out = [0.0; N];
                let mut n = 0usize;
                while let Some(v) = seq.next_element::<f64>()? {
                    if n < N {
                        out[n] = v;
                    }
                    n += 1;
                }
                if n != N {
                    return Err(serde::de::Error::custom(format!(
                        "expected a list of {N} numbers, got {n}"
                    )));
                }
                Ok(Numbers(out))
            }
        }
        d.deserialize_seq(Exactly::<N>)
    }
}

fn spanned<T, U>(src: &Source, s: Spanned<T>, key: &str, f: impl FnOnce(T) -> U) -> Val<U> {
    let span = s.span();
    Val {
        origin: src.origin(span, key),
        value: f(s.into_inner()),
    }
}

/// Limits as written (one pair, or a pair or "none" per joint) as a list.
fn limit_list(v: RawLimits) -> LimitList {
    match v {
        RawLimits::One(Numbers([a, b])) => vec![Some((a, b))],
        RawLimits::Many(list) => list
            .into_iter()
            .map(|l| match l {
                RawLimit::Range(Numbers([a, b])) => Some((a, b)),
                RawLimit::Free(FreeWord::None) => None,
            })
            .collect(),
    }
}

impl RawChain {
    pub(crate) fn settings(self, src: &Source, table: &str) -> ChainSettings {
        let k = |f: &str| format!("{table}.{f}");
        ChainSettings {
            segments: self
                .segments
                .map(|s| spanned(src, s, &k("segments"), |v| v)),
            length: self.length.map(|s| spanned(src, s, &k("length"), |v| v)),
            lengths: self.lengths.map(|s| spanned(src, s, &k("lengths"), |v| v)),
            base: self
                .base
                .map(|s| spanned(src, s, &k("base"), |Numbers([x, y])| DVec2::new(x, y))),
            angles: self.angles.map(|s| spanned(src, s, &k("angles"), |v| v)),
            angles_rad: self
                .angles_rad
                .map(|s| spanned(src, s, &k("angles_rad"), |v| v)),
            limits: self
                .limits
                .map(|s| spanned(src, s, &k("limits"), limit_list)),
            limits_rad: self
                .limits_rad
                .map(|s| spanned(src, s, &k("limits_rad"), limit_list)),
            stiffness: self.stiffness.map(|s| {
                spanned(src, s, &k("stiffness"), |v| match v {
                    OneOrMany::One(x) => vec![x],
                    OneOrMany::Many(v) => v,
                })
            }),
        }
    }
}

impl RawSolver {
    pub(crate) fn settings(self, src: &Source, table: &str) -> Result<SolverSettings, Error> {
        let k = |f: &str| format!("{table}.{f}");
        fn parsed<T: std::str::FromStr<Err = String>>(
            src: &Source,
            s: Option<Spanned<String>>,
            key: String,
        ) -> Result<Option<Val<T>>, Error> {
            let Some(s) = s else { return Ok(None) };
            let origin = src.origin(s.span(), &key);
            let value = s
                .into_inner()
                .parse::<T>()
                .map_err(|e| Error::at(&origin, e))?;
            Ok(Some(Val { value, origin }))
        }
        let limit_mode = match self.limits {
            None => None,
            Some(s) => {
                let origin = src.origin(s.span(), &k("limits"));
                let value = match s.as_ref().as_str() {
                    "hard" => LimitMode::Hard,
                    "soft" => LimitMode::Soft,
                    other => {
                        return Err(Error::at(
                            &origin,
                            format!("unknown limit mode {other:?} (expected hard or soft)"),
                        ));
                    }
                };
                Some(Val { value, origin })
            }
        };
        Ok(SolverSettings {
            solver: parsed(src, self.solver, k("solver"))?,
            mode: parsed(src, self.mode, k("mode"))?,
            tolerance: self
                .tolerance
                .map(|s| spanned(src, s, &k("tolerance"), |v| v)),
            probe: self.probe.map(|s| spanned(src, s, &k("probe"), |v| v)),
            max_iterations: self
                .max_iterations
                .map(|s| spanned(src, s, &k("max_iterations"), |v| v)),
            limit_mode,
            compare: self.compare.map(|s| spanned(src, s, &k("compare"), |v| v)),
        })
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChainFile {
    #[serde(default)]
    chain: RawChain,
    #[serde(default)]
    solver: RawSolver,
}

/// Reads a chain file's text: `[chain]` and `[solver]` tables, nothing else.
pub fn parse_chain_file(src: &Source) -> Result<(ChainSettings, SolverSettings), Error> {
    let file: ChainFile = src.deserialize(src.text)?;
    Ok((
        file.chain.settings(src, "chain"),
        file.solver.settings(src, "solver")?,
    ))
}

/// Reads and parses a chain file from disk; a missing or unreadable file names the path.
pub fn read_chain_file(path: &Path) -> Result<(ChainSettings, SolverSettings), Error> {
    let text = read_input(path, "chain file")?;
    parse_chain_file(&Source { path, text: &text })
}

/// Reads a text file that the user gave as input. Only a regular file of at most
/// [`MAX_INPUT_BYTES`] is read: a folder, a FIFO (which would block), a device (which could
/// stream forever) or a larger file is refused at once, before anything is read.
pub fn read_input(path: &Path, what: &str) -> Result<String, Error> {
    use std::io::Read;
    let fail = |why: String| Error::Setting {
        origin: None,
        message: format!("cannot read {what} {}: {why}", path.display()),
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    if meta.is_dir() {
        return Err(fail("it is a folder, not a file".into()));
    }
    if !meta.is_file() {
        return Err(fail(
            "not a regular file (a FIFO, socket or device); give a file".into(),
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(fail(format!(
            "it is {} MiB; at most 256 MiB is read",
            meta.len() >> 20
        )));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(e.to_string()))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(fail("it grew past 256 MiB while being read".into()));
    }
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..at]);
        let src = Source { path, text: &text };
        let (line, column) = src.line_col(at);
        Error::Setting {
            origin: None,
            message: format!(
                "{}:{line}:{column}: not UTF-8 text (byte {at})",
                path.display()
            ),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<(ChainSettings, SolverSettings), Error> {
        parse_chain_file(&Source {
            path: Path::new("arm.toml"),
            text,
        })
    }

    #[test]
    fn defaults_are_five_by_hundred() {
        let c = ChainSettings::default().build().unwrap();
        assert_eq!(c.len(), 5);
        assert_eq!(c.reach(), 500.0);
    }

    #[test]
    fn file_fields_are_read() {
        let (c, s) = parse(
            "[chain]\nlengths = [10, 20, 30]\nbase = [5, 6]\nlimits = [[-10, 10], \"none\", [0, 45]]\nstiffness = 2\n[solver]\nmode = \"classic\"\ntolerance = 0.5\nlimits = \"soft\"\n",
        )
        .unwrap();
        let chain = c.build().unwrap();
        assert_eq!(chain.len(), 3);
        assert_eq!(chain.base(), DVec2::new(5.0, 6.0));
        assert!(chain.joints()[1].limits.is_none());
        assert!(chain.joints()[2].limits.is_some());
        assert!(chain.joints().iter().all(|j| j.stiffness == 2.0));
        let p = s.params().unwrap();
        assert_eq!(p.mode, GradientMode::Classic);
        assert_eq!(p.tolerance, 0.5);
        assert_eq!(p.limits, LimitMode::Soft);
    }

    #[test]
    fn bad_length_in_file_names_line_and_field() {
        let (c, _) = parse("[chain]\nsegments = 2\n\nlengths = [10, -3]\n").unwrap();
        let e = c.build().unwrap_err().to_string();
        assert!(e.starts_with("arm.toml:4:11: chain.lengths:"), "{e}");
        assert!(e.contains("segment 1") && e.contains("-3"), "{e}");
    }

    #[test]
    fn unknown_field_names_line() {
        let e = parse("[chain]\nsegmnts = 2\n").unwrap_err().to_string();
        assert!(e.starts_with("arm.toml:2:1:"), "{e}");
        assert!(e.contains("segmnts"), "{e}");
    }

    #[test]
    fn segments_contradicting_lengths_is_an_error() {
        let flags = ChainSettings {
            segments: Some(Val::flag(3, "--segments")),
            lengths: Some(Val::flag(vec![10.0, 20.0], "--lengths")),
            ..Default::default()
        };
        let e = flags.build().unwrap_err().to_string();
        assert!(e.contains("--lengths") && e.contains("--segments"), "{e}");
    }

    #[test]
    fn flags_override_file() {
        let (c, _) = parse("[chain]\nlengths = [10, 20, 30]\n").unwrap();
        let flags = ChainSettings {
            length: Some(Val::flag(7.0, "--length")),
            ..Default::default()
        };
        let chain = c.overlaid(flags).build().unwrap();
        // The flag's single length replaces the file's list; the count stays the default.
        assert_eq!(chain.len(), DEFAULT_SEGMENTS);
        assert!(chain.joints().iter().all(|j| j.length == 7.0));
    }

    #[test]
    fn flag_segments_against_file_lengths_names_both() {
        let (c, _) = parse("[chain]\nlengths = [10, 20, 30]\n").unwrap();
        let flags = ChainSettings {
            segments: Some(Val::flag(5, "--segments")),
            ..Default::default()
        };
        let e = c.overlaid(flags).build().unwrap_err().to_string();
        assert!(e.contains("arm.toml:2") && e.contains("--segments"), "{e}");
    }

    #[test]
    fn zero_segments_is_an_error() {
        let s = ChainSettings {
            segments: Some(Val::flag(0, "--segments")),
            ..Default::default()
        };
        assert!(s.build().unwrap_err().to_string().contains("--segments"));
    }

    #[test]
    fn bad_mode_names_field() {
        let e = parse("[solver]\nmode = \"fast\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("arm.toml:2:8: solver.mode"), "{e}");
    }
}
