//! The error landscape: `err` (the objective of Hugo Elias's gradient method) over the angles of two joints, every other joint
//! held, sampled on a grid. It shows where a solve can go: the basin it is in, the minimum of
//! the slice, and under limits the forbidden band that keeps a chain from the better basin.
//!
//! Each axis covers one full turn: for an unlimited joint `[-pi, pi)`, for a limited one the
//! turn centred on its range, so the allowed part is in one piece. A sample is `err` at the
//! centre of its cell. Rotating the two joints moves the effector by two rotations about fixed
//! points, so one sample costs a few multiplications whatever the length of the chain.

use glam::DVec2;

use crate::error::Error;
use crate::model::Joint;
use crate::model::Skeleton;
use crate::solve::objective::joint_penalty;

/// Most samples per side.
pub const MAX_SAMPLES: usize = 1024;

/// `err` over two joints' angles.
#[derive(Debug, Clone, PartialEq)]
pub struct Landscape {
    /// The joint on the x axis and the one on the y axis (for a skeleton, canonical bones).
    pub joints: (usize, usize),
    /// Samples per side.
    pub size: usize,
    /// The angle range of each axis, `[lo, lo + 2 pi)`, radians.
    pub x_range: (f64, f64),
    /// See `x_range`.
    pub y_range: (f64, f64),
    /// `err` per sample, row by row from the lowest y angle; within a row from the lowest x.
    pub values: Vec<f64>,
    /// Whether each sample lies within both joints' limits (and, among obstacles, is free).
    pub allowed: Vec<bool>,
    /// Among obstacles (or with self-collision): whether each sample's pose collides, a bone
    /// nearer an obstacle (or another bone) than the clearance; empty without any.
    pub forbidden: Vec<bool>,
    /// The smallest and largest `err` of the allowed samples (of all, if none is allowed).
    pub min: f64,
    /// See `min`.
    pub max: f64,
    /// The allowed sample with the smallest `err`: `(x angle, y angle, err)` (with no allowed
    /// sample, the smallest projected into the limits).
    pub best: (f64, f64, f64),
    /// The held pose's own angles of the two joints.
    pub at: (f64, f64),
}

/// The pair a landscape shows for a selected joint: it and its parent (`(parent, selected)`),
/// or the first two joints without a selection or with the first selected; `None` for fewer
/// than two joints.
pub fn pair_for(parents: &[Option<usize>], selected: Option<usize>) -> Option<(usize, usize)> {
    if parents.len() < 2 {
        return None;
    }
    if let Some(s) = selected
        && let Some(Some(p)) = parents.get(s)
    {
        return Some((*p, s));
    }
    // The first bone with a parent, and that parent (a chain: 0 and 1).
    let c = parents.iter().position(|p| p.is_some())?;
    Some((parents[c]?, c))
}

fn axis(j: &Joint, now: f64) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    let lo = match j.limits {
        Some(l) => 0.5 * (l.min + l.max) - std::f64::consts::PI,
        // The turn holding the current angle, so the held pose lies on the grid's range.
        None => now - (now + std::f64::consts::PI).rem_euclid(tau),
    };
    (lo, lo + tau)
}

fn sample_angle(range: (f64, f64), k: usize, size: usize) -> f64 {
    range.0 + (k as f64 + 0.5) * (range.1 - range.0) / size as f64
}

fn rot(a: f64, v: DVec2) -> DVec2 {
    let (s, c) = a.sin_cos();
    DVec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// How a skeleton's or chain's `err` changes with two joints: evaluates it for any pair of
/// angles in O(effectors below the first joint).
struct Slice<'a> {
    /// The two joints, their current angles and positions.
    joints: [&'a Joint; 2],
    now: [f64; 2],
    start: [f64; 2],
    pivots: [DVec2; 2],
    /// Effectors moved by the first joint only, by both (position, target, weight), and the
    /// fixed sum of the others' `w d^2`.
    by_first: Vec<(DVec2, DVec2, f64)>,
    by_both: Vec<(DVec2, DVec2, f64)>,
    fixed_sq: f64,
    total_w: f64,
    reach: f64,
    /// Every other joint's penalty.
    rest_penalty: f64,
}

impl Slice<'_> {
    fn err(&self, a: f64, b: f64) -> f64 {
        let (d0, d1) = (a - self.now[0], b - self.now[1]);
        let (s0, c0) = d0.sin_cos();
        let (s1, c1) = d1.sin_cos();
        let r0 = |v: DVec2| DVec2::new(c0 * v.x - s0 * v.y, s0 * v.x + c0 * v.y);
        let r1 = |v: DVec2| DVec2::new(c1 * v.x - s1 * v.y, s1 * v.x + c1 * v.y);
        let [p0, p1] = self.pivots;
        let mut sq = self.fixed_sq;
        for &(e, t, w) in &self.by_first {
            sq += w * (p0 + r0(e - p0) - t).length_squared();
        }
        let q = p0 + r0(p1 - p0);
        for &(e, t, w) in &self.by_both {
            sq += w * (q + r0(r1(e - p1)) - t).length_squared();
        }
        (sq.max(0.0) / self.total_w).sqrt() / self.reach
            + self.rest_penalty
            + joint_penalty(self.joints[0], self.start[0], a)
            + joint_penalty(self.joints[1], self.start[1], b)
    }

    fn allowed(&self, a: f64, b: f64) -> bool {
        let ok = |j: &Joint, x: f64| j.limits.is_none_or(|l| l.contains(x));
        ok(self.joints[0], a) && ok(self.joints[1], b)
    }

    fn clamp(&self, a: f64, b: f64) -> (f64, f64) {
        let c = |j: &Joint, x: f64| j.limits.map_or(x, |l| l.clamp(x));
        (c(self.joints[0], a), c(self.joints[1], b))
    }

    fn sample(
        &self,
        joints: (usize, usize),
        size: usize,
        forbid: Option<&dyn Fn(f64, f64) -> bool>,
    ) -> Result<Landscape, Error> {
        if !(2..=MAX_SAMPLES).contains(&size) {
            return Err(Error::BadParam {
                name: "landscape samples",
                value: size as f64,
                reason: "must be from 2 to 1024 per side".into(),
            });
        }
        let xr = axis(self.joints[0], self.now[0]);
        let yr = axis(self.joints[1], self.now[1]);
        let xs: Vec<f64> = (0..size).map(|k| sample_angle(xr, k, size)).collect();
        let ys: Vec<f64> = (0..size).map(|k| sample_angle(yr, k, size)).collect();
        // The y joint's part per row, then per sample one rotation about the x joint.
        let [p0, p1] = self.pivots;
        let pen0: Vec<f64> = xs
            .iter()
            .map(|&a| joint_penalty(self.joints[0], self.start[0], a))
            .collect();
        let rot0: Vec<(f64, f64)> = xs.iter().map(|&a| (a - self.now[0]).sin_cos()).collect();
        let mut values = Vec::with_capacity(size * size);
        let mut allowed = Vec::with_capacity(size * size);
        let mut moved: Vec<DVec2> = Vec::with_capacity(self.by_both.len());
        let simple = self.by_first.is_empty() && self.by_both.len() == 1 && self.fixed_sq == 0.0;
        for &b in &ys {
            let pen1 = joint_penalty(self.joints[1], self.start[1], b);
            // Effectors below the y joint, turned by it: offsets from the x joint.
            moved.clear();
            moved.extend(
                self.by_both
                    .iter()
                    .map(|&(e, _, _)| p1 - p0 + rot(b - self.now[1], e - p1)),
            );
            for (k, &(s, c)) in rot0.iter().enumerate() {
                let r0 = |v: DVec2| DVec2::new(c * v.x - s * v.y, s * v.x + c * v.y);
                let sq = if simple {
                    let (_, t, w) = self.by_both[0];
                    w * (p0 + r0(moved[0]) - t).length_squared()
                } else {
                    let mut sq = self.fixed_sq;
                    for &(e, t, w) in &self.by_first {
                        sq += w * (p0 + r0(e - p0) - t).length_squared();
                    }
                    for (&v, &(_, t, w)) in moved.iter().zip(&self.by_both) {
                        sq += w * (p0 + r0(v) - t).length_squared();
                    }
                    sq
                };
                let e = (sq.max(0.0) / self.total_w).sqrt() / self.reach
                    + self.rest_penalty
                    + pen0[k]
                    + pen1;
                values.push(e);
                allowed.push(self.allowed(xs[k], b));
            }
        }
        // Among obstacles: the poses that collide, forbidden as the limits forbid.
        let mut forbidden = Vec::new();
        if let Some(f) = forbid {
            for (i, ok) in allowed.iter_mut().enumerate() {
                let hit = f(xs[i % size], ys[i / size]);
                forbidden.push(hit);
                *ok &= !hit;
            }
        }
        let mut best = (f64::NAN, f64::NAN, f64::INFINITY);
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        // Over the allowed samples; a range narrower than a cell has none, and then over all,
        // the best projected into the limits.
        let any_allowed = allowed.iter().any(|a| *a);
        for (i, (&v, &ok)) in values.iter().zip(&allowed).enumerate() {
            if (any_allowed && !ok) || !v.is_finite() {
                continue;
            }
            min = min.min(v);
            max = max.max(v);
            if v < best.2 {
                best = (xs[i % size], ys[i / size], v);
            }
        }
        if !any_allowed && best.0.is_finite() {
            let (a, b) = self.clamp(best.0, best.1);
            best = (a, b, self.err(a, b));
        }
        Ok(Landscape {
            joints,
            size,
            x_range: xr,
            y_range: yr,
            values,
            allowed,
            forbidden,
            min,
            max,
            best,
            at: (self.now[0], self.now[1]),
        })
    }

    /// A pattern search (64 directions) from `(a, b)` within the limits, steps from `h`
    /// halving on failure down to 1e-13 and doubling on success:
    /// the local minimum of the slice there, `(a, b, err)`.
    fn refine(&self, a: f64, b: f64, h: f64) -> (f64, f64, f64) {
        let (mut a, mut b) = self.clamp(a, b);
        let mut e = self.err(a, b);
        // 64 directions round the circle: at the tip of the cone where the effector meets the
        // target the way down can be a thin wedge that the axes alone miss.
        let dirs: Vec<(f64, f64)> = (0..64)
            .map(|k| {
                let (s, c) = (k as f64 * std::f64::consts::TAU / 64.0).sin_cos();
                (c, s)
            })
            .collect();
        let h0 = h;
        let mut h = h;
        // Steps double after a success (up to the first), so a thin valley is walked, not
        // crawled; at most a bounded number of evaluations.
        let mut budget = 200_000usize;
        while h > 1e-13 && budget > 0 {
            budget -= 1;
            // The best of the directions, not the first that gains: a first gain can lead
            // out of the basin the search started in, along its rim, into a worse one.
            let mut best = (a, b, e);
            for &(ca, cb) in &dirs {
                let (da, db) = (h * ca, h * cb);
                let (x, y) = self.clamp(a + da, b + db);
                let v = self.err(x, y);
                if v < best.2 {
                    best = (x, y, v);
                }
            }
            let better = best.2 < e;
            (a, b, e) = best;
            if better {
                h = (2.0 * h).min(h0);
            } else {
                h *= 0.5;
            }
        }
        (a, b, e)
    }
}

fn check_pair(n: usize, joints: (usize, usize)) -> Result<(), Error> {
    if joints.0 >= n || joints.1 >= n || joints.0 == joints.1 {
        return Err(Error::BadParam {
            name: "landscape joints",
            value: joints.0.max(joints.1) as f64,
            reason: "must be two different joints of the chain".into(),
        });
    }
    Ok(())
}

fn penalty_rest(js: &[Joint], start: &[f64], now: &[f64], skip: (usize, usize)) -> f64 {
    js.iter()
        .zip(start)
        .zip(now)
        .enumerate()
        .filter(|(i, _)| *i != skip.0 && *i != skip.1)
        .map(|(_, ((j, &a0), &a))| joint_penalty(j, a0, a))
        .sum()
}

fn slice<'a>(
    sk: &'a Skeleton,
    start: &[f64],
    targets: &[Option<DVec2>],
    joints: (usize, usize),
) -> Result<Slice<'a>, Error> {
    let n = sk.len();
    check_pair(n, joints)?;
    let (i, j) = (joints.0.min(joints.1), joints.0.max(joints.1));
    let ends = sk.subtree_ends();
    if !(i..ends[i]).contains(&j) {
        return Err(Error::BadParam {
            name: "landscape joints",
            value: j as f64,
            reason: "the second bone must lie below the first".into(),
        });
    }
    if targets.len() != sk.effectors().len() || start.len() != n {
        return Err(Error::CountMismatch {
            what: "targets and start angles".into(),
            expected: sk.effectors().len(),
            got: targets.len(),
        });
    }
    let (starts, tips) = sk.bone_positions();
    let now = sk.angles();
    let (mut by_first, mut by_both, mut fixed, mut total_w) = (Vec::new(), Vec::new(), 0.0, 0.0);
    for (e, t) in sk.effectors().iter().zip(targets) {
        let Some(t) = *t else { continue };
        crate::model::check_point(&format!("target of {}", e.name), t)?;
        let p = tips[e.bone];
        total_w += e.weight;
        if (j..ends[j]).contains(&e.bone) {
            by_both.push((p, t, e.weight));
        } else if (i..ends[i]).contains(&e.bone) {
            by_first.push((p, t, e.weight));
        } else {
            fixed += e.weight * (p - t).length_squared();
        }
    }
    if total_w == 0.0 {
        total_w = 1.0;
    }
    Ok(Slice {
        joints: [&sk.joints()[i], &sk.joints()[j]],
        now: [now[i], now[j]],
        start: [start[i], start[j]],
        pivots: [starts[i], starts[j]],
        by_first,
        by_both,
        fixed_sq: fixed,
        total_w,
        reach: sk.reach(),
        rest_penalty: penalty_rest(sk.joints(), start, &now, (i, j)),
    })
}

/// The landscape of a body's `err` (as the gradient solver measures it) toward `targets` (one
/// per effector, `None`: free) over two bones, the second below the first (canonical indices;
/// the lower is the x axis), every other bone held at its current angle, with `start` the pose
/// at the start of the solve (for stiffness), `size` samples per side.
pub fn error_landscape(
    sk: &Skeleton,
    start: &[f64],
    targets: &[Option<DVec2>],
    joints: (usize, usize),
    size: usize,
) -> Result<Landscape, Error> {
    error_landscape_among(sk, start, targets, joints, size, 0.0)
}

/// [`error_landscape`] with the body's obstacles (and self-collision) at `clearance`: the
/// samples whose pose collides are [`Landscape::forbidden`] (and not allowed).
pub fn error_landscape_among(
    sk: &Skeleton,
    start: &[f64],
    targets: &[Option<DVec2>],
    joints: (usize, usize),
    size: usize,
    clearance: f64,
) -> Result<Landscape, Error> {
    let s = slice(sk, start, targets, joints)?;
    let (i, j) = (joints.0.min(joints.1), joints.0.max(joints.1));
    if !sk.has_world() {
        return s.sample((i, j), size, None);
    }
    let fk = std::cell::RefCell::new((crate::model::Kinematics::default(), sk.angles()));
    let collides = |a: f64, b: f64| {
        let (fk, angles) = &mut *fk.borrow_mut();
        (angles[i], angles[j]) = (a, b);
        fk.run(sk, angles, crate::model::std_directions);
        crate::model::margin(sk, fk, clearance) < 0.0
    };
    s.sample((i, j), size, Some(&collides))
}

/// The local minimum of the same slice from `(x, y)` (angles of the landscape's x and y
/// joints), staying within their limits: `(x, y, err)`.
pub fn local_minimum(
    sk: &Skeleton,
    start: &[f64],
    targets: &[Option<DVec2>],
    joints: (usize, usize),
    from: (f64, f64),
    step: f64,
) -> Result<(f64, f64, f64), Error> {
    let s = slice(sk, start, targets, joints)?;
    Ok(s.refine(from.0, from.1, step))
}

impl Landscape {
    /// The angles at the centre of cell `(column, row)`.
    pub fn angles_at(&self, col: usize, row: usize) -> (f64, f64) {
        (
            sample_angle(self.x_range, col, self.size),
            sample_angle(self.y_range, row, self.size),
        )
    }

    /// The `k` lowest allowed samples, lowest first, as `(x angle, y angle, err)`: with the
    /// local minima, the starts of local searches that find a basin narrower than a cell
    /// (the tip of the cone where the effector meets the target).
    pub fn lowest_samples(&self, k: usize) -> Vec<(f64, f64, f64)> {
        let mut idx: Vec<usize> = (0..self.values.len())
            .filter(|&i| self.allowed[i] && self.values[i].is_finite())
            .collect();
        crate::solve::rank_by(&mut idx, &self.values);
        idx.truncate(k);
        idx.into_iter()
            .map(|i| {
                let (x, y) = self.angles_at(i % self.size, i / self.size);
                (x, y, self.values[i])
            })
            .collect()
    }

    /// The grid's local minima: every allowed sample no higher than any allowed neighbour
    /// (eight around it, the axes wrapping round the turn), lowest first, as
    /// `(x angle, y angle, err)`. Each is the start of a local search for one basin's
    /// minimum, the first the landscape's `best`.
    pub fn local_minima(&self) -> Vec<(f64, f64, f64)> {
        let n = self.size;
        let mut out = Vec::new();
        for row in 0..n {
            for col in 0..n {
                let i = row * n + col;
                let v = self.values[i];
                if !(self.allowed[i] && v.is_finite()) {
                    continue;
                }
                let mut lowest = true;
                'around: for dr in [n - 1, 0, 1] {
                    for dc in [n - 1, 0, 1] {
                        let k = (row + dr) % n * n + (col + dc) % n;
                        if k != i && self.allowed[k] && self.values[k] < v {
                            lowest = false;
                            break 'around;
                        }
                    }
                }
                if lowest {
                    let (x, y) = self.angles_at(col, row);
                    out.push((x, y, v));
                }
            }
        }
        // Lowest first, ties in the order found (through the crate's one sort).
        let values: Vec<f64> = out.iter().map(|o| o.2).collect();
        let mut order: Vec<usize> = (0..out.len()).collect();
        crate::solve::rank_by(&mut order, &values);
        let mut out: Vec<(f64, f64, f64)> = order.iter().map(|&k| out[k]).collect();
        if out.is_empty() && self.best.2.is_finite() {
            // No allowed sample (a range narrower than a cell): the projected best.
            out.push(self.best);
        }
        out
    }

    /// The sample nearest the angles `(x, y)` (taken modulo a turn into the axes' ranges):
    /// `(column, row)`.
    pub fn cell_of(&self, x: f64, y: f64) -> (usize, usize) {
        let f = |v: f64, r: (f64, f64)| {
            let t = (v - r.0).rem_euclid(r.1 - r.0) / (r.1 - r.0);
            ((t * self.size as f64) as usize).min(self.size - 1)
        };
        (f(x, self.x_range), f(y, self.y_range))
    }
}
