//! The broad phase of self-collision: which pairs of bones can be near at all, found by a
//! sorted sweep over the bones' boxes instead of all `n (n - 1) / 2` pairs. Each bone's box
//! (the box of its two ends) is grown by a margin of its own; two bones whose grown boxes do
//! not overlap are farther apart than the sum of their margins (a segment lies in its box, and
//! the distance between two boxes is at most that between anything inside them). The boxes are
//! sorted by their left edge and each is compared only with those that start before its right
//! edge: `O(n log n)` plus the pairs that overlap.
//!
//! Below [`BROAD`] bones every pair is taken, in order, as before: the broad phase changes
//! what is computed, never a result.

use super::obstacle::{Gap, segment_gap, share_joint};
use super::skeleton::{Kinematics, Skeleton};

/// From this many bones on, self-collision's pairs come from the sweep.
pub(crate) const BROAD: usize = 48;

/// Reusable scratch of the sweep.
#[derive(Debug, Clone, Default)]
pub(crate) struct Sweep {
    /// Per bone: its grown box's left, right, bottom and top.
    boxes: Vec<[f64; 4]>,
    /// The bones by their boxes' left edges (kept from the last sweep: the next pose of a
    /// motion barely changes it).
    order: Vec<usize>,
    /// The left edges, and the pairs' keys for sorting them.
    keys: Vec<f64>,
    /// Scratch for sorting the pairs.
    rank: Vec<usize>,
    /// The pairs found, `(i, j)` with `i < j`.
    pub(crate) pairs: Vec<(usize, usize)>,
}

impl Sweep {
    /// Every pair of bones of `sk` at the positions `fk` that share no joint and whose boxes,
    /// bone `c`'s grown by `grow(c)`, overlap, into `pairs` in the order `(i, j)` ascending
    /// (the order of the loop over all pairs) when `sorted`, else in the sweep's order.
    pub(crate) fn near(
        &mut self,
        sk: &Skeleton,
        fk: &Kinematics,
        grow: &dyn Fn(usize) -> f64,
        sorted: bool,
    ) {
        let n = sk.len();
        self.boxes.clear();
        for c in 0..n {
            let (p, q) = (fk.start[c], fk.tip[c]);
            let g = grow(c);
            self.boxes.push([
                p.x.min(q.x) - g,
                p.x.max(q.x) + g,
                p.y.min(q.y) - g,
                p.y.max(q.y) + g,
            ]);
        }
        if self.order.len() != n {
            self.order.clear();
            self.order.extend(0..n);
        }
        self.keys.clear();
        self.keys.extend(self.boxes.iter().map(|b| b[0]));
        super::rank_by(&mut self.order, &self.keys);
        self.pairs.clear();
        let parents = sk.parents();
        for (k, &i) in self.order.iter().enumerate() {
            let a = &self.boxes[i];
            for &j in &self.order[k + 1..] {
                let b = &self.boxes[j];
                if b[0] > a[1] {
                    break;
                }
                if b[2] > a[3] || a[2] > b[3] {
                    continue;
                }
                let (i, j) = if i < j { (i, j) } else { (j, i) };
                if !share_joint(parents, i, j) {
                    self.pairs.push((i, j));
                }
            }
        }
        if sorted {
            // By `i n + j` (exact in a double for any body's size): the loop's order.
            self.keys.clear();
            self.keys
                .extend(self.pairs.iter().map(|&(i, j)| (i * n + j) as f64));
            self.rank.clear();
            self.rank.extend(0..self.pairs.len());
            super::rank_by(&mut self.rank, &self.keys);
            let sorted: Vec<(usize, usize)> = self.rank.iter().map(|&k| self.pairs[k]).collect();
            self.pairs = sorted;
        }
    }
}

/// Every pair of bones that share no joint whose gap is below `limit` (finite), with it, in
/// the order `(i, j)` ascending.
pub(crate) fn self_gaps_below(
    sk: &Skeleton,
    fk: &Kinematics,
    limit: f64,
    each: &mut dyn FnMut(usize, usize, Gap),
) {
    let n = sk.len();
    let gap = |i: usize, j: usize| segment_gap(fk.start[i], fk.tip[i], fk.start[j], fk.tip[j]);
    if n < BROAD || !limit.is_finite() {
        let parents = sk.parents();
        for i in 0..n {
            for j in i + 1..n {
                if share_joint(parents, i, j) {
                    continue;
                }
                let g = gap(i, j);
                if g.distance < limit {
                    each(i, j, g);
                }
            }
        }
        return;
    }
    let mut sweep = Sweep::default();
    // A pair whose boxes are more than `limit` apart is farther than `limit`.
    sweep.near(sk, fk, &|_| 0.5 * limit.max(0.0), true);
    for &(i, j) in &sweep.pairs {
        let g = gap(i, j);
        if g.distance < limit {
            each(i, j, g);
        }
    }
}

/// The smallest gap between two bones that share no joint (infinite if there is no such
/// pair): the sweep with growing margins, each round four times the last, until a pair is
/// within it.
pub(crate) fn nearest_self(sk: &Skeleton, fk: &Kinematics) -> f64 {
    let n = sk.len();
    let mut best = f64::INFINITY;
    if n < BROAD {
        self_gaps_below(sk, fk, f64::INFINITY, &mut |_, _, g| {
            best = best.min(g.distance)
        });
        return best;
    }
    // Start at the shortest bone's length: bones of a folded body are about that near.
    let shortest = sk
        .joints()
        .iter()
        .map(|j| j.length)
        .fold(f64::INFINITY, f64::min);
    let mut within = shortest.max(1e-3);
    let span = sk.joints().iter().map(|j| j.length).sum::<f64>() * 2.0 + 1.0;
    loop {
        self_gaps_below(sk, fk, within, &mut |_, _, g| best = best.min(g.distance));
        if best < within || within > span {
            break;
        }
        within *= 4.0;
    }
    // A margin past twice the body's length takes every pair: the last round is exact.
    best
}
