//! A script's `[path]` as written turned into a [`TargetPath`]: keyframes, a shape, or
//! per-frame samples, each checked where it was given.

use super::*;

pub(super) fn parse_path(mut cx: Ctx, p: &Spanned<RawPath>) -> Result<TargetPath, Error> {
    let r = p.get_ref();
    let kinds = [r.points.is_some(), r.shape.is_some(), r.samples.is_some()];
    let given = kinds.iter().filter(|k| **k).count();
    if given != 1 {
        return Err(cx.err(
            p,
            "path",
            format!(
                "give exactly one of `points` (keyframes), `shape`, or `samples` (got {given})"
            ),
        ));
    }
    // Every other field must belong to the kind of path given.
    let (kind, allowed): (String, &[&str]) = if r.points.is_some() {
        ("keyframes (`points`)".into(), &["points", "interpolation"])
    } else if r.samples.is_some() {
        ("`samples`".into(), &["samples"])
    } else {
        let shape = r.shape.as_ref().map_or("", |s| s.get_ref().as_str());
        let fields: &[&str] = match shape {
            "circle" => &["shape", "center", "radius", "duration", "loops"],
            "ellipse" => &["shape", "center", "radii", "duration", "loops"],
            "lissajous" => &[
                "shape",
                "center",
                "radii",
                "frequencies",
                "phase",
                "duration",
                "loops",
            ],
            "line" => &["shape", "from", "to", "duration", "loops"],
            // An unknown shape is reported below, by name.
            _ => &[
                "shape",
                "center",
                "radius",
                "radii",
                "frequencies",
                "phase",
                "from",
                "to",
                "duration",
                "loops",
            ],
        };
        (format!("shape {shape:?}"), fields)
    };
    if let Some((name, at)) = r.given().into_iter().find(|(n, _)| !allowed.contains(n)) {
        return Err(Error::at(
            &cx.src.origin(at..at, &format!("path.{name}")),
            format!(
                "does not apply to {kind}; it takes only {}",
                allowed
                    .iter()
                    .map(|a| format!("`{a}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    if let Some(points) = &r.points {
        let key = "path.points";
        let list = points.get_ref();
        if list.is_empty() {
            return Err(cx.err(points, key, "needs at least one [t, x, y] key"));
        }
        let mut out = Vec::with_capacity(list.len());
        let mut angles = Vec::new();
        if list.iter().any(|k| k.len() == 4) {
            angles.reserve(list.len());
        }
        for (i, key_numbers) in list.iter().enumerate() {
            let (t, x, y, a) = match key_numbers[..] {
                [t, x, y] => (t, x, y, None),
                [t, x, y, a] => (t, x, y, Some(a)),
                _ => {
                    return Err(cx.err(
                        points,
                        key,
                        format!(
                            "key {i}: expected a list of 3 numbers (or 4 with an angle in degrees), got {}",
                            key_numbers.len()
                        ),
                    ));
                }
            };
            if let Some(a) = a
                && !a.is_finite()
            {
                return Err(cx.err(
                    points,
                    key,
                    format!(
                        "key {i}: the angle {} must be a finite number of degrees",
                        Num(a)
                    ),
                ));
            }
            // Reduced once, exactly, where it is read; between keys the angle turns the
            // shorter arc from one reduced angle to the next.
            if angles.capacity() > 0 {
                angles.push(a.map_or(f64::NAN, crate::model::wrap_degrees));
            }
            if !(t.is_finite() && x.is_finite() && y.is_finite()) {
                return Err(cx.err(
                    points,
                    key,
                    format!(
                        "key {i}: [{}, {}, {}] must be finite numbers",
                        Num(t),
                        Num(x),
                        Num(y)
                    ),
                ));
            }
            if x.abs().max(y.abs()) > MAX_COORD {
                return Err(cx.err(
                    points,
                    key,
                    format!(
                        "key {i}: the point [{}, {}] must be at most {} pixels in magnitude",
                        Num(x),
                        Num(y),
                        Num(MAX_COORD)
                    ),
                ));
            }
            if t < 0.0 {
                return Err(cx.err(points, key, format!("key {i}: time {t} is negative")));
            }
            if let Some(&(prev, _)) = out.last()
                && t <= prev
            {
                return Err(cx.err(
                    points,
                    key,
                    format!("key {i}: time {t} is not after the previous key's {prev}"),
                ));
            }
            if t > 3600.0 {
                return Err(cx.err(points, key, format!("key {i}: time {t} s is over an hour")));
            }
            out.push((t, DVec2::new(x, y)));
        }
        let interpolation = match &r.interpolation {
            None => Interpolation::Linear,
            Some(s) => match s.get_ref().as_str() {
                "linear" => Interpolation::Linear,
                "smooth" => Interpolation::Smooth,
                other => {
                    return Err(cx.err(
                        s,
                        "path.interpolation",
                        format!("unknown interpolation {other:?} (expected linear or smooth)"),
                    ));
                }
            },
        };
        return Ok(TargetPath::Keyframes {
            points: out,
            interpolation,
            angles,
        });
    }
    if let Some(samples) = &r.samples {
        let (out, angles) = match cx.samples.take() {
            Some(read_ahead) => read_ahead,
            None => {
                let list = samples.get_ref();
                if let Some(i) = list.iter().position(|s| s.len() != 2 && s.len() != 3) {
                    return Err(cx.err(
                        samples,
                        "path.samples",
                        format!(
                            "sample {i}: expected [x, y] or [x, y, angle] (two or three numbers), got {}",
                            list[i].len()
                        ),
                    ));
                }
                let points = list.iter().map(|s| DVec2::new(s[0], s[1]));
                let angles = if list.iter().any(|s| s.len() == 3) {
                    let angle = |s: &Vec<f64>| s.get(2).copied().unwrap_or(samples::NO_ANGLE);
                    list.iter().map(angle).collect()
                } else {
                    Vec::new()
                };
                (points.collect(), angles)
            }
        };
        if let Some(i) = angles
            .iter()
            .position(|a| a.is_infinite() || samples::given_nan(*a))
        {
            return Err(cx.err(
                samples,
                "path.samples",
                format!(
                    "sample {i}: the angle {} must be a finite number of degrees",
                    Num(angles[i])
                ),
            ));
        }
        // Reduced once, exactly, where they are read (a sample without one keeps its mark).
        let angles: Vec<f64> = (angles.into_iter())
            .map(|a| {
                if a.is_finite() {
                    crate::model::wrap_degrees(a)
                } else {
                    a
                }
            })
            .collect();
        if out.is_empty() {
            return Err(cx.err(samples, "path.samples", "needs at least one [x, y] sample"));
        }
        for (i, p) in out.iter().enumerate() {
            let given = !samples::is_free(*p);
            if given && !p.is_finite() {
                return Err(cx.err(
                    samples,
                    "path.samples",
                    format!(
                        "sample {i}: [{}, {}] must be finite numbers",
                        Num(p.x),
                        Num(p.y)
                    ),
                ));
            }
            if p.x.abs().max(p.y.abs()) > MAX_COORD {
                return Err(cx.err(
                    samples,
                    "path.samples",
                    format!(
                        "sample {i}: [{}, {}] must be at most {} pixels in magnitude",
                        Num(p.x),
                        Num(p.y),
                        Num(MAX_COORD)
                    ),
                ));
            }
        }
        return Ok(TargetPath::Samples(out, angles));
    }
    let shape_s = r.shape.as_ref().expect("checked above");
    let dur = cx.need(&r.duration, p, "duration", "a shape")?;
    let duration = cx.positive(dur, "path.duration")?;
    let loops = match &r.loops {
        Some(l) => cx.positive(l, "path.loops")?,
        None => 1.0,
    };
    if duration * loops > 3600.0 {
        return Err(cx.err(dur, "path.duration", "duration x loops is over an hour"));
    }
    let what = format!("shape {:?}", shape_s.get_ref());
    let center = || -> Result<DVec2, Error> {
        cx.point(cx.need(&r.center, p, "center", &what)?, "path.center")
    };
    let radii = || -> Result<DVec2, Error> {
        let s = cx.need(&r.radii, p, "radii", &what)?;
        let v = cx.point(s, "path.radii")?;
        if v.x < 0.0 || v.y < 0.0 {
            return Err(cx.err(s, "path.radii", "must not be negative"));
        }
        Ok(v)
    };
    let shape = match shape_s.get_ref().as_str() {
        "circle" => {
            let rs = cx.need(&r.radius, p, "radius", &what)?;
            Shape::Circle {
                center: center()?,
                radius: cx.length(rs, "path.radius")?,
            }
        }
        "ellipse" => Shape::Ellipse {
            center: center()?,
            radii: radii()?,
        },
        "lissajous" => {
            let f = match &r.frequencies {
                Some(f) => cx.point(f, "path.frequencies")?,
                None => DVec2::new(1.0, 2.0),
            };
            let phase = match &r.phase {
                Some(ph) => cx.finite(ph, "path.phase")?.to_radians(),
                None => 0.0,
            };
            Shape::Lissajous {
                center: center()?,
                radii: radii()?,
                frequencies: (f.x, f.y),
                phase,
            }
        }
        "line" => Shape::Line {
            from: cx.point(cx.need(&r.from, p, "from", &what)?, "path.from")?,
            to: cx.point(cx.need(&r.to, p, "to", &what)?, "path.to")?,
        },
        other => {
            return Err(cx.err(
                shape_s,
                "path.shape",
                format!("unknown shape {other:?} (expected circle, ellipse, lissajous or line)"),
            ));
        }
    };
    Ok(TargetPath::Shape {
        shape,
        duration,
        loops,
    })
}
