//! Targets CSV files of `ikchain solve --targets`: a chain's `x,y` rows (and an `angle`
//! column), a skeleton's `NAME.x,NAME.y` columns (and `NAME.angle`). Both are read frame by
//! frame ([`TargetFrames`]), so a file at the input bound is never all in memory.

use std::io::Read;
use std::path::{Path, PathBuf};

use glam::DVec2;

use crate::error::{Error, Num};
use crate::limits::MAX_COORD;
use crate::model::Skeleton;
use crate::settings::Source;

/// A chain's targets file: a point per frame, and per frame an angle goal in degrees (`None`:
/// none that frame; the list is empty when no row has one).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChainTargets {
    /// The points, one per frame.
    pub points: Vec<DVec2>,
    /// The angle goals, degrees, one per frame, or empty.
    pub angles: Vec<Option<f64>>,
}

/// One frame of a targets file: a target per effector in [`Skeleton::effectors`] order
/// (`None`: free; a chain's one), and the angle goals in degrees, one per effector (`None`:
/// none), or empty when the file has no angle column.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TargetFrame {
    /// The targets, one per effector.
    pub targets: Vec<Option<DVec2>>,
    /// The angle goals, degrees, one per effector, or empty.
    pub angles: Vec<Option<f64>>,
}

/// Reads a targets CSV file (see [`parse_targets`]).
pub fn read_targets(path: &Path) -> Result<ChainTargets, Error> {
    collect_chain(open_target_frames(path, None)?)
}

/// The one CSV dialect ikchain reads (targets files, a chain's and a skeleton's), over any
/// reader (a file read as it goes): rows read as records (a header is told by the caller), `#`
/// comments, rows of any length; the readers trim each cell they read (cheaper than the csv
/// crate's trimming, which rebuilds every record).
fn csv_reader_of<R: Read>(r: R) -> csv::Reader<R> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(r)
}

/// Parses `x,y` lines, or `x,y,angle` (an angle goal in degrees; an empty angle cell: none
/// that frame): an optional `x,y` or `x,y,angle` header, `#` comments and blank lines
/// allowed. Every number must be finite and a coordinate at most 1e12 pixels in magnitude;
/// errors name file:line.
pub fn parse_targets(src: &Source) -> Result<ChainTargets, Error> {
    collect_chain(TargetFrames::chain(src.path, src.text.as_bytes()))
}

fn collect_chain<R: Read>(frames: TargetFrames<R>) -> Result<ChainTargets, Error> {
    let mut t = ChainTargets::default();
    for frame in frames {
        let frame = frame?;
        let angle = frame.angles.first().copied().flatten();
        t.points.extend(frame.targets.iter().flatten());
        if angle.is_some() && t.angles.is_empty() {
            t.angles.resize(t.points.len() - 1, None);
        }
        if angle.is_some() || !t.angles.is_empty() {
            t.angles.push(angle);
        }
    }
    Ok(t)
}

/// Opens a targets CSV file to read frame by frame: a skeleton's (`Some`: its header is read
/// and checked now) or a chain's.
pub fn open_target_frames(
    path: &Path,
    skeleton: Option<&Skeleton>,
) -> Result<TargetFrames<std::io::BufReader<std::io::Take<std::fs::File>>>, Error> {
    let file = std::io::BufReader::new(crate::settings::open_input(path, "targets file")?);
    match skeleton {
        Some(sk) => TargetFrames::skeleton(path, file, sk),
        None => Ok(TargetFrames::chain(path, file)),
    }
}

/// A targets CSV read frame by frame as it goes: each item a frame or the error of its row
/// (file:line); a file without a frame is an error. Nothing follows an error.
pub struct TargetFrames<R: Read> {
    path: PathBuf,
    reader: csv::Reader<R>,
    /// The row being read (one record reused for every row).
    record: csv::StringRecord,
    layout: Layout,
    /// Frames given so far.
    frames: usize,
    done: bool,
}

/// How a file's rows are read.
enum Layout {
    /// `x,y` or `x,y,angle`: the header's field count once a row (or the header) set it, and
    /// whether the next row is the first (which may be a header).
    Chain { fields: Option<usize>, first: bool },
    /// A skeleton's named columns.
    Skeleton(Columns),
}

/// A skeleton targets file's header: for each column its effector and axis (0 x, 1 y, 2
/// angle), the header's cells and the effectors' names (for messages).
struct Columns {
    header: csv::StringRecord,
    columns: Vec<(usize, usize)>,
    names: Vec<String>,
    any_angle: bool,
}

/// A row's file:line, for messages (formatted only when one is said).
#[derive(Clone, Copy)]
struct At<'a>(&'a Path, u64);

impl std::fmt::Display for At<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.0.display(), self.1)
    }
}

fn setting(message: String) -> Error {
    Error::Setting {
        origin: None,
        message,
    }
}

fn csv_error(path: &Path, e: &csv::Error) -> Error {
    let line = e.position().map_or(0, |p| p.line());
    setting(format!("{}:{line}: malformed CSV: {e}", path.display()))
}

impl<R: Read> TargetFrames<R> {
    /// A chain's targets, read from `r` (named `path` in messages).
    pub fn chain(path: &Path, r: R) -> Self {
        Self {
            path: path.to_path_buf(),
            reader: csv_reader_of(r),
            record: csv::StringRecord::new(),
            layout: Layout::Chain {
                fields: None,
                first: true,
            },
            frames: 0,
            done: false,
        }
    }

    /// A skeleton's targets, read from `r`: the header naming `NAME.x,NAME.y` columns (in any
    /// order; an effector without columns is free) is read and checked here.
    pub fn skeleton(path: &Path, r: R, sk: &Skeleton) -> Result<Self, Error> {
        let mut reader = csv_reader_of(r);
        let mut header = csv::StringRecord::new();
        if !reader
            .read_record(&mut header)
            .map_err(|e| csv_error(path, &e))?
        {
            return Err(setting(format!(
                "{}: empty; a skeleton's targets file starts with a header of NAME.x,NAME.y columns",
                path.display()
            )));
        }
        let columns = skeleton_columns(path, header, sk)?;
        Ok(Self {
            path: path.to_path_buf(),
            reader,
            record: csv::StringRecord::new(),
            layout: Layout::Skeleton(columns),
            frames: 0,
            done: false,
        })
    }

    /// Frames given so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The next frame, `None` at the end of the file.
    fn step(&mut self) -> Result<Option<TargetFrame>, Error> {
        loop {
            let more = (self.reader)
                .read_record(&mut self.record)
                .map_err(|e| csv_error(&self.path, &e))?;
            if !more {
                if self.frames == 0 {
                    return Err(setting(format!(
                        "{}: no targets in the file",
                        self.path.display()
                    )));
                }
                return Ok(None);
            }
            let record = &self.record;
            let at = At(&self.path, record.position().map_or(0, |p| p.line()));
            let frame = match &mut self.layout {
                Layout::Chain { fields, first } => chain_row(record, fields, first, at)?,
                Layout::Skeleton(c) => Some(c.row(record, at)?),
            };
            if let Some(f) = frame {
                self.frames += 1;
                return Ok(Some(f));
            }
        }
    }
}

impl<R: Read> Iterator for TargetFrames<R> {
    type Item = Result<TargetFrame, Error>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let r = self.step();
        self.done = !matches!(r, Ok(Some(_)));
        r.transpose()
    }
}

/// A chain's row: `None` for its header.
fn chain_row(
    record: &csv::StringRecord,
    fields: &mut Option<usize>,
    first: &mut bool,
    at: At,
) -> Result<Option<TargetFrame>, Error> {
    let fits = match *fields {
        Some(n) => record.len() == n,
        None => record.len() == 2 || record.len() == 3,
    };
    if !fits {
        let expected = match *fields {
            Some(2) => "two fields x,y (as the header)",
            Some(_) => "three fields x,y,angle (as the header)",
            None => "two fields x,y or three x,y,angle",
        };
        return Err(setting(format!(
            "{at}: expected {expected}, got {}",
            record.len()
        )));
    }
    let (x, y, a) = (
        record[0].trim(),
        record[1].trim(),
        record.get(2).map(str::trim),
    );
    let header = x.eq_ignore_ascii_case("x")
        && y.eq_ignore_ascii_case("y")
        && a.is_none_or(|a| a.eq_ignore_ascii_case("angle"));
    if std::mem::take(first) && header {
        *fields = Some(record.len());
        return Ok(None);
    }
    let num = |s: &str, name: &str| -> Result<f64, Error> {
        let v: f64 = s
            .parse()
            .map_err(|_| setting(format!("{at}: {name} {s:?} is not a number")))?;
        if !v.is_finite() {
            return Err(setting(format!(
                "{at}: {name} {s:?} is not a finite number"
            )));
        }
        if v.abs() > MAX_COORD {
            return Err(setting(format!(
                "{at}: {name} {} must be at most {} pixels in magnitude",
                Num(v),
                Num(MAX_COORD)
            )));
        }
        Ok(v)
    };
    let angle = match a {
        None | Some("") => None,
        Some(a) => {
            if x.is_empty() || y.is_empty() {
                return Err(setting(format!(
                    "{at}: an angle needs its x,y (got angle {a:?} without a point)"
                )));
            }
            Some(angle_cell(a).map_err(|e| setting(format!("{at}: angle {e}")))?)
        }
    };
    let point = DVec2::new(num(x, "x")?, num(y, "y")?);
    Ok(Some(TargetFrame {
        targets: vec![Some(point)],
        angles: if record.len() == 3 {
            vec![angle]
        } else {
            Vec::new()
        },
    }))
}

/// An angle cell, degrees: a finite number, reduced exactly into (-180, 180].
fn angle_cell(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{s:?} is not a finite number of degrees"));
    }
    Ok(crate::model::wrap_degrees(v))
}

/// Reads a skeleton targets CSV (see [`parse_skeleton_targets`]).
pub fn read_skeleton_targets(path: &Path, sk: &Skeleton) -> Result<SkeletonTargets, Error> {
    collect_skeleton(open_target_frames(path, Some(sk))?, sk)
}

/// The frames of a skeleton's targets CSV, 16 bytes per effector and frame (10^7 frames of
/// one effector: 160 MB); [`TargetFrames`] reads them one at a time instead.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonTargets {
    effectors: usize,
    /// Frame after frame, one point per effector; NaN for a free one.
    flat: Vec<DVec2>,
    /// Frame after frame, one angle goal per effector, degrees; NaN for none; empty when the
    /// file has no `NAME.angle` column.
    angles: Vec<f64>,
}

impl SkeletonTargets {
    /// Frames.
    pub fn len(&self) -> usize {
        self.flat.len() / self.effectors.max(1)
    }

    /// No frames (never, once read: a file without one is an error).
    pub fn is_empty(&self) -> bool {
        self.flat.is_empty()
    }

    /// Frame `k`'s targets, one per effector in [`Skeleton::effectors`] order (`None`: free).
    pub fn frame(&self, k: usize) -> Vec<Option<DVec2>> {
        self.flat[k * self.effectors..(k + 1) * self.effectors]
            .iter()
            .map(|p| p.is_finite().then_some(*p))
            .collect()
    }

    /// The frames in order.
    pub fn frames(&self) -> impl Iterator<Item = Vec<Option<DVec2>>> + '_ {
        (0..self.len()).map(|k| self.frame(k))
    }

    /// Frame `k`'s angle goals, degrees, one per effector (`None`: none); empty when the file
    /// has no `NAME.angle` column.
    pub fn frame_angles(&self, k: usize) -> Vec<Option<f64>> {
        if self.angles.is_empty() {
            return Vec::new();
        }
        self.angles[k * self.effectors..(k + 1) * self.effectors]
            .iter()
            .map(|a| a.is_finite().then_some(*a))
            .collect()
    }
}

/// Parses a targets CSV for a skeleton: a header naming `NAME.x,NAME.y` columns (in any order;
/// an effector without columns is free), then one row per frame; an empty pair of cells leaves
/// that effector free in that frame. Rows give one target per effector in
/// [`Skeleton::effectors`] order.
pub fn parse_skeleton_targets(src: &Source, sk: &Skeleton) -> Result<SkeletonTargets, Error> {
    collect_skeleton(
        TargetFrames::skeleton(src.path, src.text.as_bytes(), sk)?,
        sk,
    )
}

fn collect_skeleton<R: Read>(
    frames: TargetFrames<R>,
    sk: &Skeleton,
) -> Result<SkeletonTargets, Error> {
    let mut t = SkeletonTargets {
        effectors: sk.effectors().len(),
        flat: Vec::new(),
        angles: Vec::new(),
    };
    for frame in frames {
        let frame = frame?;
        t.flat
            .extend(frame.targets.iter().map(|p| p.unwrap_or(DVec2::NAN)));
        t.angles
            .extend(frame.angles.iter().map(|a| a.unwrap_or(f64::NAN)));
    }
    Ok(t)
}

/// Checks a skeleton targets file's header against the skeleton.
fn skeleton_columns(
    path: &Path,
    header: csv::StringRecord,
    sk: &Skeleton,
) -> Result<Columns, Error> {
    let at = At(path, header.position().map_or(1, |p| p.line()));
    let mut columns = Vec::with_capacity(header.len());
    let mut seen = vec![[false; 3]; sk.effectors().len()];
    for cell in header.iter().map(str::trim) {
        let (name, axis) = match cell.rsplit_once('.') {
            Some((n, "x")) => (n, 0),
            Some((n, "y")) => (n, 1),
            Some((n, "angle")) => (n, 2),
            _ => {
                return Err(setting(format!(
                    "{at}: column {cell:?} is not NAME.x, NAME.y or NAME.angle"
                )));
            }
        };
        let Some(e) = sk.effector_index(name) else {
            let names = crate::model::name_list(&sk.effector_names());
            return Err(setting(format!(
                "{at}: column {cell:?} names no effector (the effectors: {names})"
            )));
        };
        if seen[e][axis] {
            return Err(setting(format!("{at}: column {cell:?} appears twice")));
        }
        seen[e][axis] = true;
        columns.push((e, axis));
    }
    for (e, s) in seen.iter().enumerate() {
        let name = &sk.effectors()[e].name;
        if s[0] != s[1] {
            return Err(setting(format!(
                "{at}: {name}.x and {name}.y come together (only one is given)"
            )));
        }
        if s[2] && !s[0] {
            return Err(setting(format!(
                "{at}: {name}.angle needs {name}.x and {name}.y (an angle needs its x,y)"
            )));
        }
    }
    Ok(Columns {
        header,
        columns,
        names: sk.effectors().iter().map(|e| e.name.clone()).collect(),
        any_angle: seen.iter().any(|s| s[2]),
    })
}

impl Columns {
    /// A row: one target per effector (and angle goals when the file has an angle column).
    fn row(&self, record: &csv::StringRecord, at: At) -> Result<TargetFrame, Error> {
        if record.len() != self.columns.len() {
            return Err(setting(format!(
                "{at}: expected {} fields as in the header, got {}",
                self.columns.len(),
                record.len()
            )));
        }
        let m = self.names.len();
        let mut cells = vec![[None::<f64>; 3]; m];
        for (k, (cell, &(e, axis))) in record.iter().zip(&self.columns).enumerate() {
            let cell = cell.trim();
            if cell.is_empty() {
                continue;
            }
            if axis == 2 {
                let a = angle_cell(cell)
                    .map_err(|err| setting(format!("{at}: {}.angle {err}", self.names[e])))?;
                cells[e][2] = Some(a);
                continue;
            }
            let v: f64 = cell
                .parse()
                .map_err(|_| setting(format!("{at}: {cell:?} is not a number")))?;
            if !v.is_finite() || v.abs() > MAX_COORD {
                return Err(setting(format!(
                    "{at}: {} must be a finite number of pixels, at most {} in magnitude (got {cell})",
                    self.header.get(k).unwrap_or("").trim(),
                    Num(MAX_COORD)
                )));
            }
            cells[e][axis] = Some(v);
        }
        let mut frame = TargetFrame {
            targets: Vec::with_capacity(m),
            angles: Vec::with_capacity(if self.any_angle { m } else { 0 }),
        };
        for (c, name) in cells.iter().zip(&self.names) {
            frame.targets.push(match c {
                [Some(x), Some(y), _] => Some(DVec2::new(*x, *y)),
                [None, None, None] => None,
                [None, None, Some(a)] => {
                    return Err(setting(format!(
                        "{at}: {name}.angle {} needs its {name}.x and {name}.y (an angle needs its x,y)",
                        Num(*a)
                    )));
                }
                _ => {
                    return Err(setting(format!(
                        "{at}: {name}.x and {name}.y must both be given or both be empty"
                    )));
                }
            });
            if self.any_angle {
                frame.angles.push(c[2]);
            }
        }
        Ok(frame)
    }
}
