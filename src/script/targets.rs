//! Targets CSV files of `ikchain solve --targets`: a chain's `x,y` rows (and an `angle`
//! column), a skeleton's `NAME.x,NAME.y` columns (and `NAME.angle`).

use std::path::Path;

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

/// Reads a targets CSV file (see [`parse_targets`]).
pub fn read_targets(path: &Path) -> Result<ChainTargets, Error> {
    let text = crate::settings::read_input(path, "targets file")?;
    parse_targets(&Source { path, text: &text })
}

/// The one CSV dialect ikchain reads (targets files, a chain's and a skeleton's): rows read as
/// records (a header is told by the caller), `#` comments, cells trimmed, rows of any length.
pub(super) fn csv_reader(text: &str) -> csv::Reader<&[u8]> {
    csv_reader_of(text.as_bytes())
}

/// [`csv_reader`] over any reader (a file read as it goes).
pub(super) fn csv_reader_of<R: std::io::Read>(r: R) -> csv::Reader<R> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(r)
}

/// Parses `x,y` lines, or `x,y,angle` (an angle goal in degrees; an empty angle cell: none
/// that frame): an optional `x,y` or `x,y,angle` header, `#` comments and blank lines
/// allowed. Every number must be finite and a coordinate at most 1e12 pixels in magnitude;
/// errors name file:line.
pub fn parse_targets(src: &Source) -> Result<ChainTargets, Error> {
    let path = src.path;
    let mut reader = csv_reader(src.text);
    let fail = |message: String| Error::Setting {
        origin: None,
        message,
    };
    let mut targets = Vec::new();
    let mut angles: Vec<Option<f64>> = Vec::new();
    // The header's fields, if any: 2 (x,y) or 3 (x,y,angle).
    let mut fields = None;
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            fail(format!("{}:{line}: malformed CSV: {e}", path.display()))
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let at = || format!("{}:{line}", path.display());
        let header = |r: &csv::StringRecord| {
            r[0].eq_ignore_ascii_case("x")
                && r[1].eq_ignore_ascii_case("y")
                && r.get(2).is_none_or(|a| a.eq_ignore_ascii_case("angle"))
        };
        let fits = match fields {
            Some(n) => record.len() == n,
            None => record.len() == 2 || record.len() == 3,
        };
        if !fits {
            let expected = match fields {
                Some(2) => "two fields x,y (as the header)",
                Some(_) => "three fields x,y,angle (as the header)",
                None => "two fields x,y or three x,y,angle",
            };
            return Err(fail(format!(
                "{}: expected {expected}, got {}",
                at(),
                record.len()
            )));
        }
        if i == 0 && header(&record) {
            fields = Some(record.len());
            continue;
        }
        let num = |s: &str, name: &str| -> Result<f64, Error> {
            let v: f64 = s
                .parse()
                .map_err(|_| fail(format!("{}: {name} {s:?} is not a number", at())))?;
            if !v.is_finite() {
                return Err(fail(format!(
                    "{}: {name} {s:?} is not a finite number",
                    at()
                )));
            }
            if v.abs() > MAX_COORD {
                return Err(fail(format!(
                    "{}: {name} {} must be at most {} pixels in magnitude",
                    at(),
                    Num(v),
                    Num(MAX_COORD)
                )));
            }
            Ok(v)
        };
        let angle = match record.get(2) {
            None | Some("") => None,
            Some(a) => {
                if record[0].is_empty() || record[1].is_empty() {
                    return Err(fail(format!(
                        "{}: an angle needs its x,y (got angle {a:?} without a point)",
                        at()
                    )));
                }
                Some(angle_cell(a).map_err(|e| fail(format!("{}: angle {e}", at())))?)
            }
        };
        targets.push(DVec2::new(num(&record[0], "x")?, num(&record[1], "y")?));
        if angle.is_some() && angles.is_empty() {
            angles.resize(targets.len() - 1, None);
        }
        if angle.is_some() || !angles.is_empty() {
            angles.push(angle);
        }
    }
    if targets.is_empty() {
        return Err(fail(format!("{}: no targets in the file", path.display())));
    }
    Ok(ChainTargets {
        points: targets,
        angles,
    })
}

/// An angle cell, degrees: a finite number.
fn angle_cell(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("{s:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{s:?} is not a finite number of degrees"));
    }
    Ok(v)
}

/// Reads a skeleton targets CSV (see [`parse_skeleton_targets`]).
pub fn read_skeleton_targets(path: &Path, sk: &Skeleton) -> Result<SkeletonTargets, Error> {
    let file = crate::settings::open_input(path, "targets file")?;
    let reader = csv_reader_of(std::io::BufReader::new(file));
    parse_skeleton_rows(path, reader, sk)
}

/// The frames of a skeleton's targets CSV, 16 bytes per effector and frame (10^7 frames of
/// one effector: 160 MB), read from the file as it goes.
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
    parse_skeleton_rows(src.path, csv_reader(src.text), sk)
}

fn parse_skeleton_rows<R: std::io::Read>(
    path: &Path,
    mut reader: csv::Reader<R>,
    sk: &Skeleton,
) -> Result<SkeletonTargets, Error> {
    let fail = |message: String| Error::Setting {
        origin: None,
        message,
    };
    let mut records = reader.records();
    let csv_err = |e: csv::Error| {
        let line = e.position().map_or(0, |p| p.line());
        fail(format!("{}:{line}: malformed CSV: {e}", path.display()))
    };
    let Some(header) = records.next() else {
        return Err(fail(format!(
            "{}: empty; a skeleton's targets file starts with a header of NAME.x,NAME.y columns",
            path.display()
        )));
    };
    let header = header.map_err(csv_err)?;
    let hline = header.position().map_or(1, |p| p.line());
    // For each column: (effector, 0 for x / 1 for y / 2 for the angle).
    let mut columns = Vec::with_capacity(header.len());
    let mut seen = vec![[false; 3]; sk.effectors().len()];
    for cell in header.iter() {
        let (name, axis) = match cell.rsplit_once('.') {
            Some((n, "x")) => (n, 0),
            Some((n, "y")) => (n, 1),
            Some((n, "angle")) => (n, 2),
            _ => {
                return Err(fail(format!(
                    "{}:{hline}: column {cell:?} is not NAME.x, NAME.y or NAME.angle",
                    path.display()
                )));
            }
        };
        let Some(e) = sk.effector_index(name) else {
            let names = crate::model::name_list(&sk.effector_names());
            return Err(fail(format!(
                "{}:{hline}: column {cell:?} names no effector (the effectors: {names})",
                path.display()
            )));
        };
        if seen[e][axis] {
            return Err(fail(format!(
                "{}:{hline}: column {cell:?} appears twice",
                path.display()
            )));
        }
        seen[e][axis] = true;
        columns.push((e, axis));
    }
    for (e, s) in seen.iter().enumerate() {
        let name = &sk.effectors()[e].name;
        if s[0] != s[1] {
            return Err(fail(format!(
                "{}:{hline}: {name}.x and {name}.y come together (only one is given)",
                path.display()
            )));
        }
        if s[2] && !s[0] {
            return Err(fail(format!(
                "{}:{hline}: {name}.angle needs {name}.x and {name}.y (an angle needs its x,y)",
                path.display()
            )));
        }
    }
    let m = sk.effectors().len();
    let any_angle = seen.iter().any(|s| s[2]);
    let mut flat: Vec<DVec2> = Vec::new();
    let mut angles: Vec<f64> = Vec::new();
    let mut cells = vec![[None::<f64>; 3]; m];
    for record in records {
        let record = record.map_err(csv_err)?;
        let line = record.position().map_or(0, |p| p.line());
        let at = || format!("{}:{line}", path.display());
        if record.len() != columns.len() {
            return Err(fail(format!(
                "{}: expected {} fields as in the header, got {}",
                at(),
                columns.len(),
                record.len()
            )));
        }
        cells.iter_mut().for_each(|c| *c = [None; 3]);
        for (cell, &(e, axis)) in record.iter().zip(&columns) {
            if cell.is_empty() {
                continue;
            }
            if axis == 2 {
                let a = angle_cell(cell).map_err(|err| {
                    let name = &sk.effectors()[e].name;
                    fail(format!("{}: {name}.angle {err}", at()))
                })?;
                cells[e][2] = Some(a);
                continue;
            }
            let v: f64 = cell
                .parse()
                .map_err(|_| fail(format!("{}: {cell:?} is not a number", at())))?;
            if !v.is_finite() || v.abs() > MAX_COORD {
                return Err(fail(format!(
                    "{}: {} must be a finite number of pixels, at most {} in magnitude (got {cell})",
                    at(),
                    header
                        .get(columns.iter().position(|c| *c == (e, axis)).unwrap_or(0))
                        .unwrap_or(""),
                    Num(MAX_COORD)
                )));
            }
            cells[e][axis] = Some(v);
        }
        for (e, c) in cells.iter().enumerate() {
            let name = &sk.effectors()[e].name;
            flat.push(match c {
                [Some(x), Some(y), _] => DVec2::new(*x, *y),
                [None, None, None] => DVec2::NAN,
                [None, None, Some(a)] => {
                    return Err(fail(format!(
                        "{}: {name}.angle {} needs its {name}.x and {name}.y (an angle needs its x,y)",
                        at(),
                        Num(*a)
                    )));
                }
                _ => {
                    return Err(fail(format!(
                        "{}: {name}.x and {name}.y must both be given or both be empty",
                        at()
                    )));
                }
            });
            if any_angle {
                angles.push(c[2].unwrap_or(f64::NAN));
            }
        }
    }
    if flat.is_empty() {
        return Err(fail(format!("{}: no targets in the file", path.display())));
    }
    Ok(SkeletonTargets {
        effectors: m,
        flat,
        angles,
    })
}
