//! `[chain]` and `[solver]` as written in a file, their spans turned into origins, and the
//! readers of chain files (regular files of at most [`MAX_INPUT_BYTES`]).

use std::fmt;
use std::path::Path;

use glam::DVec2;
use serde::Deserialize;
use toml::Spanned;

use super::{ChainSettings, LimitList, Origin, SolverSettings, Val};
use crate::error::Error;
use crate::limits::MAX_INPUT_BYTES;
use crate::solve::LimitMode;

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
    pole: Option<Spanned<Numbers<2>>>,
    /// Slide ranges, pixels: written as limits are (one type, one reader for both).
    slides: Option<Spanned<RawLimits>>,
    /// The rest pose, degrees (relative, as `angles`), or in exact radians.
    rest: Option<Spanned<Vec<f64>>>,
    rest_rad: Option<Spanned<Vec<f64>>>,
    /// Bones that share no joint are kept from crossing each other.
    self_collision: Option<Spanned<bool>>,
}

/// The `[[obstacle]]` tables (`value`, under `key`, as `key[k]` in messages; `None`: none) as
/// obstacles, each checked: a table of one of `circle = [x, y, r]` and `segment = [x1, y1,
/// x2, y2]`, finite, a radius > 0. Read from the TOML value (the page's module stays small:
/// no reader of their own); a message names the file, the line of the `[[key]]` table, and
/// the field.
pub(crate) fn obstacle_list(
    src: &Source,
    value: Option<&toml::Value>,
    key: &str,
    line_of: &dyn Fn(usize) -> Option<usize>,
) -> Result<Vec<crate::model::Obstacle>, Error> {
    use crate::model::Obstacle;
    let Some(value) = value else {
        return Ok(Vec::new());
    };
    let at = |k: Option<usize>, m: String| {
        let line = k
            .and_then(line_of)
            .map(|l| format!(":{l}"))
            .unwrap_or_default();
        let field = k.map_or(key.to_string(), |k| format!("{key}[{k}]"));
        Error::Setting {
            origin: None,
            message: format!("{}{line}: {field}: {m}", src.path.display()),
        }
    };
    let Some(list) = value.as_array() else {
        return Err(at(None, "expected [[obstacle]] tables".into()));
    };
    let mut out = Vec::with_capacity(list.len());
    for (k, o) in list.iter().enumerate() {
        let Some(t) = o.as_table() else {
            return Err(at(
                Some(k),
                "expected a table with circle or segment".into(),
            ));
        };
        if let Some(other) = t.keys().find(|f| *f != "circle" && *f != "segment") {
            return Err(at(
                Some(k),
                format!("unknown field `{other}` (expected circle or segment)"),
            ));
        }
        let numbers = |f: &str, n: usize| -> Result<Option<Vec<f64>>, Error> {
            let Some(v) = t.get(f) else { return Ok(None) };
            let v: Option<Vec<f64>> = v.as_array().and_then(|a| {
                a.iter()
                    .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                    .collect()
            });
            match v {
                Some(v) if v.len() == n => Ok(Some(v)),
                _ => Err(at(Some(k), format!("{f}: expected a list of {n} numbers"))),
            }
        };
        let made = match (numbers("circle", 3)?, numbers("segment", 4)?) {
            (Some(c), None) => Obstacle::circle(c[0], c[1], c[2]),
            (None, Some(s)) => Obstacle::segment(s[0], s[1], s[2], s[3]),
            (Some(_), Some(_)) => Err("give circle or segment, not both".into()),
            (None, None) => Err("give circle = [x, y, r] or segment = [x1, y1, x2, y2]".into()),
        };
        out.push(made.map_err(|e| at(Some(k), e))?);
    }
    Ok(out)
}

/// The line (from 1) of the `k`-th `[[header]]` table in `text`, if written so.
pub(crate) fn header_line(text: &str, header: &str, k: usize) -> Option<usize> {
    let want = format!("[[{header}]]");
    text.lines()
        .enumerate()
        .filter(|(_, l)| l.trim() == want)
        .nth(k)
        .map(|(i, _)| i + 1)
}

/// A file's `[[obstacle]]` tables as a setting (none given: `None`).
pub(crate) fn obstacles_setting(
    src: &Source,
    value: Option<&toml::Value>,
) -> Result<Option<Val<Vec<crate::model::Obstacle>>>, Error> {
    let line_of = |k| header_line(src.text, "obstacle", k);
    let list = obstacle_list(src, value, "obstacle", &line_of)?;
    if list.is_empty() {
        return Ok(None);
    }
    let line = line_of(0).unwrap_or(1);
    Ok(Some(Val {
        origin: Origin::File {
            path: src.path.to_path_buf(),
            line,
            column: 1,
            key: "obstacle[0]".into(),
        },
        value: list,
    }))
}

#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "expected [min, max] for every joint, or a list with [min, max] or \"none\" per joint"
)]
enum RawLimits {
    One(Numbers<2>),
    Many(Vec<RawLimit>),
}

#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "expected [min, max] or \"none\"")]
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
    population: Option<Spanned<usize>>,
    limits: Option<Spanned<String>>,
    compare: Option<Spanned<bool>>,
    angle_weight: Option<Spanned<f64>>,
    angle_tolerance: Option<Spanned<f64>>,
    softness: Option<Spanned<f64>>,
    stretch: Option<Spanned<f64>>,
    rest_weight: Option<Spanned<f64>>,
    clearance: Option<Spanned<f64>>,
    restarts: Option<Spanned<usize>>,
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
        let mut message = plain_words(e.message().trim());
        // The parser points at the repeated key or table name but does not say it.
        if message == "duplicate key"
            && let Some(key) = e.span().and_then(|s| self.text.get(s))
        {
            let key = key.trim().trim_matches(['[', ']']).trim();
            if !key.is_empty() {
                message = format!("duplicate key `{key}`: it is given twice");
            }
        }
        Error::Setting {
            origin: None,
            message: format!("{}:{line}:{column}: {field}{message}", self.path.display()),
        }
    }

    /// Deserializes `text` (this file's text, or a copy of the same length with parts
    /// blanked) as TOML. Every error names file:line:col and (with the `field-paths`
    /// feature, which the binary has) the dotted field.
    pub(crate) fn deserialize<'de, T: Deserialize<'de>>(&self, text: &'de str) -> Result<T, Error> {
        let de = toml::de::Deserializer::parse(text).map_err(|e| self.toml_error(&e, None))?;
        #[cfg(feature = "field-paths")]
        return serde_path_to_error::deserialize(de).map_err(|e| {
            let field = field_path(e.path());
            self.toml_error(e.inner(), (!field.is_empty()).then_some(field.as_str()))
        });
        // Without it (the web page: the path tracker is an eighth of its module), file:line:col
        // alone.
        #[cfg(not(feature = "field-paths"))]
        T::deserialize(de).map_err(|e| self.toml_error(&e, None))
    }
}

/// The dotted field of a deserialization path (`chain.limits[2]`), leaving out the inner
/// parts of `toml::Spanned`.
#[cfg(feature = "field-paths")]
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
            slides: self
                .slides
                .map(|s| spanned(src, s, &k("slides"), limit_list)),
            rest: self.rest.map(|s| spanned(src, s, &k("rest"), |v| v)),
            rest_rad: self
                .rest_rad
                .map(|s| spanned(src, s, &k("rest_rad"), |v| v)),
            stiffness: self.stiffness.map(|s| {
                spanned(src, s, &k("stiffness"), |v| match v {
                    OneOrMany::One(x) => vec![x],
                    OneOrMany::Many(v) => v,
                })
            }),
            pole: self
                .pole
                .map(|s| spanned(src, s, &k("pole"), |Numbers([x, y])| DVec2::new(x, y))),
            self_collision: self
                .self_collision
                .map(|s| spanned(src, s, &k("self_collision"), |v| v)),
            obstacles: None,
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
            population: self
                .population
                .map(|s| spanned(src, s, &k("population"), |v| v)),
            limit_mode,
            compare: self.compare.map(|s| spanned(src, s, &k("compare"), |v| v)),
            angle_weight: self
                .angle_weight
                .map(|s| spanned(src, s, &k("angle_weight"), |v| v)),
            angle_tolerance: self
                .angle_tolerance
                .map(|s| spanned(src, s, &k("angle_tolerance"), |v| v)),
            softness: self
                .softness
                .map(|s| spanned(src, s, &k("softness"), |v| v)),
            stretch: self.stretch.map(|s| spanned(src, s, &k("stretch"), |v| v)),
            rest_weight: self
                .rest_weight
                .map(|s| spanned(src, s, &k("rest_weight"), |v| v)),
            clearance: self
                .clearance
                .map(|s| spanned(src, s, &k("clearance"), |v| v)),
            restarts: self
                .restarts
                .map(|s| spanned(src, s, &k("restarts"), |v| v)),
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
    obstacle: Option<toml::Value>,
}

/// Reads a chain file's text: `[chain]`, `[solver]` and `[[obstacle]]` tables, nothing else.
pub fn parse_chain_file(src: &Source) -> Result<(ChainSettings, SolverSettings), Error> {
    let file: ChainFile = src.deserialize(src.text)?;
    let mut chain = file.chain.settings(src, "chain");
    chain.obstacles = obstacles_setting(src, file.obstacle.as_ref())?;
    Ok((chain, file.solver.settings(src, "solver")?))
}

/// Reads and parses a chain file from disk; a missing or unreadable file names the path.
pub fn read_chain_file(path: &Path) -> Result<(ChainSettings, SolverSettings), Error> {
    let text = read_input(path, "chain file")?;
    parse_chain_file(&Source { path, text: &text })
}

/// Opens a file that the user gave as input, for reading as it goes, with [`read_input`]'s
/// checks (a regular file of at most [`MAX_INPUT_BYTES`]); at most that much is read.
pub fn open_input(path: &Path, what: &str) -> Result<std::io::Take<std::fs::File>, Error> {
    use std::io::Read;
    let fail = |why: String| Error::Setting {
        origin: None,
        message: format!("cannot read {what} {}: {why}", path.display()),
    };
    check_input(path, &fail)?;
    let file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    Ok(file.take(MAX_INPUT_BYTES))
}

/// What [`read_input`] and [`open_input`] refuse before reading.
fn check_input(path: &Path, fail: &dyn Fn(String) -> Error) -> Result<u64, Error> {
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
            "it is {} MiB; at most {} MiB is read",
            meta.len() >> 20,
            MAX_INPUT_BYTES >> 20
        )));
    }
    Ok(meta.len())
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
    let len = check_input(path, &fail)?;
    let file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(e.to_string()))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(fail(format!(
            "it grew past {} MiB while being read",
            MAX_INPUT_BYTES >> 20
        )));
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
