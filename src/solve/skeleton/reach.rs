//! What a target asks of a path's reach, once for every method, before its solve: stretch
//! (the path's bones lengthened toward a target beyond it) and Spine's softness (a target near
//! full extension eased toward the base).

use super::*;

impl SolveState {
    /// Stretch, once for every method, before the solve: each effector with a target beyond
    /// its path's rest reach `R` (the rest lengths from the base to it) asks for the factor
    /// `d / R` (a hair more, so the target lies inside the stretched reach), at most
    /// `params.stretch`; every bone takes the largest factor of the paths through it (so each
    /// path is at least as long as its own asks), the others their rest length. Stretch off
    /// puts every bone back at its rest length. Called on targets `load` has checked. True if
    /// some bone's length changed.
    pub(crate) fn stretch(
        &mut self,
        sk: &mut Skeleton,
        targets: &[Option<DVec2>],
        params: &SolveParams,
    ) -> bool {
        self.stretched.clear();
        if params.stretch == 1.0 {
            let was = sk.is_stretched();
            let rest = vec![1.0; sk.len()];
            self.set_stretch_free(sk, &rest, params);
            return was;
        }
        let n = sk.len();
        let parents = sk.parents();
        // Per path: the fixed bones' rest lengths, and the sliding bones' longest (a
        // sliding bone never stretches: it slides).
        let mut rest_path = vec![0.0f64; n];
        let mut slide_path = vec![0.0f64; n];
        for c in 0..n {
            let j = &sk.joints()[c];
            let (fixed, slid) = match j.slide {
                Some(s) => (0.0, s.max),
                None => (sk.rest_length(c), 0.0),
            };
            rest_path[c] = parents[c].map_or(0.0, |p| rest_path[p]) + fixed;
            slide_path[c] = parents[c].map_or(0.0, |p| slide_path[p]) + slid;
        }
        let mut factors = vec![1.0f64; n];
        for (e, t) in sk.effectors().iter().zip(targets) {
            let Some(t) = t else {
                self.stretched.push(None);
                continue;
            };
            let (reach, slid) = (rest_path[e.bone], slide_path[e.bone]);
            let d = crate::solve::distance(*t, sk.base());
            // A hair more than the target asks (within the tolerance), so that it lies
            // inside the stretched reach, not at its singular edge.
            let margin = (0.5 * params.tolerance).min(1e-6 * d);
            let f = if d > reach + slid && reach > 0.0 {
                ((d + margin - slid) / reach).min(params.stretch)
            } else {
                1.0
            };
            self.stretched.push(Some(f));
            let mut b = Some(e.bone);
            while let Some(c) = b {
                factors[c] = factors[c].max(f);
                b = parents[c];
            }
        }
        let was: Vec<f64> = sk.joints().iter().map(|j| j.length).collect();
        if self.set_stretch_free(sk, &factors, params) < 1.0 {
            // Part of the way: each effector's factor is its own bone's.
            for (e, f) in sk.effectors().iter().zip(&mut self.stretched) {
                if let Some(f) = f {
                    *f = sk.joints()[e.bone].length / sk.rest_length(e.bone);
                }
            }
        }
        sk.joints().iter().zip(&was).any(|(j, &l)| j.length != l)
    }

    /// Every bone at its rest length times its factor in `factors` (1: at rest), the change
    /// of lengths fenced as a turn is: among obstacles each length goes straight from what it
    /// is toward that as far as every bone stays free (a stretch that would push a bone into
    /// an obstacle, or a release that would pull one in, stops at contact). The fraction of
    /// the way taken (1: all of it).
    fn set_stretch_free(
        &mut self,
        sk: &mut Skeleton,
        factors: &[f64],
        params: &SolveParams,
    ) -> f64 {
        self.fence.begin(sk, params);
        if !self.fence.on {
            sk.set_stretch(factors);
            return 1.0;
        }
        let n = sk.len();
        let from = sk.lengths();
        let to: Vec<f64> = (0..n)
            .map(|c| match sk.joints()[c].slide {
                Some(_) => from[c],
                None => sk.rest_length(c) * factors[c].max(1.0),
            })
            .collect();
        let angles = sk.angles();
        let t = self.fence.lengths_reach(sk, &angles, &to);
        if t >= 1.0 {
            sk.set_stretch(factors);
            return 1.0;
        }
        let part: Vec<f64> = (0..n)
            .map(|c| (from[c] + t * (to[c] - from[c])) / sk.rest_length(c))
            .collect();
        sk.set_stretch(&part);
        t
    }
}

/// Spine's soft IK: a target `t` whose distance `d` from `base` is past `reach - softness` is
/// eased toward the base to `reach - softness + e - e^2 / (4 softness)` for the excess
/// `e = d - (reach - softness)` up to `2 softness` (and to `reach` beyond): a curve that leaves
/// the straight line with its slope and meets full extension flat, so a chain straightens
/// smoothly as its target moves out through the edge of its reach. A softness beyond the
/// reach acts as the reach (the easing starts at the base), so an eased target never passes
/// through the base.
pub(crate) fn soft_target(base: DVec2, reach: f64, softness: f64, t: DVec2) -> DVec2 {
    // A softness beyond the reach eases from the base: as the reach itself.
    let softness = softness.min(reach);
    let to_t = t - base;
    let d = to_t.length();
    let start = reach - softness;
    let e = d - start;
    if e.is_nan() || e <= 0.0 || !d.is_finite() || softness <= 0.0 {
        return t;
    }
    let eased = if e >= 2.0 * softness {
        reach
    } else {
        start + e - e * e / (4.0 * softness)
    };
    base + to_t * (eased / d)
}
