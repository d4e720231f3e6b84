//! The genetic algorithm over poses, written once for every body. A generation:
//!
//! - the population (`params.population` poses) always holds the pose the solve started from,
//!   so the best pose is never worse than where the frame began, and the best `ELITE` poses
//!   pass unchanged (elitism);
//! - every other pose is bred: two parents, each the better of two drawn at random (tournament
//!   selection), a blend crossover per joint (`a + u (b - a)`, `u` uniform in
//!   `[-BLEND, 1 + BLEND]`), then a Gaussian mutation whose scale shrinks with the best pose's
//!   error (its RMS distance in reaches, times an adaptive factor), is scaled per joint by the
//!   reach over the joint's lever (the longest path below it: a joint near the tips must turn
//!   further to move them as far) and divided by `1 + stiffness`; a joint with no target below
//!   it is never mutated;
//! - fitness is `err` (distance plus the limit and stiffness penalties), and every
//!   pose is projected into its limits, with hard and soft limits alike (as CCD, FABRIK and
//!   the Jacobian methods do: the solved pose of a body is always kept within its limits).
//!
//! An iteration is a generation. The solve stops at the tolerance, at `max_iterations`, or when
//! the best `err` has not improved (relative 1e-9) over [`STALL`] generations. A solve whose
//! best pose is closer (RMS) than its start by less than `SETTLE_PX` or [`MIN_GAIN`] of the
//! start's distance is not taken: the pose stays and the solve counts no iteration. The random
//! numbers are a SplitMix64 stream from a fixed seed, so the same input gives the same output
//! bit for bit.

use super::gradient::rms;
use super::*;
use crate::solve::iterations::GeneticDetail;

/// Generations without an improvement of the best `err` after which the solve ends.
const STALL: usize = 50;
/// The blend crossover's reach beyond the parents, as a fraction of their difference.
const BLEND: f64 = 0.25;
/// The least gain of a solve, as a fraction of its RMS distance at the start, for its pose to
/// be taken (a search drifts along flat directions by far more than it gains there).
const MIN_GAIN: f64 = 1e-7;
/// The differential children's scale of the parents' difference.
const DIFFERENTIAL: f64 = 0.7;
/// The seed of every solve's stream (so a solve is reproducible).
const SEED: u64 = 0x1ced_c4a1_5eed_2d1c;

/// SplitMix64 (Steele, Lea and Flood 2014): a 64-bit state stepped by a constant, then mixed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SplitMix64(u64);

impl SplitMix64 {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `0..n` (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }

    /// Standard normal (Box-Muller, one of the pair).
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.unit();
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The genetic algorithm's buffers.
#[derive(Debug, Clone, Default)]
pub(crate) struct Population {
    poses: Vec<f64>,
    errs: Vec<f64>,
    dist: Vec<f64>,
    next: Vec<f64>,
    order: Vec<usize>,
    fk: Kinematics,
    /// Per joint, its mutation's scale relative to `sigma` (0: no target below it).
    gain: Vec<f64>,
}

impl SolveState {
    /// `err` and the RMS distance (reaches) of a pose, by forward kinematics into `fk`.
    fn fitness(&self, sk: &Skeleton, fk: &mut Kinematics, pose: &[f64]) -> (f64, f64) {
        fk.run(sk, pose, directions);
        // Among obstacles a member that is not free is never chosen.
        if !self.fence.free(sk, fk) {
            return (f64::INFINITY, f64::INFINITY);
        }
        let s2 = self.sq_sum(fk);
        (
            err(
                (s2.max(0.0) / self.total_w).sqrt(),
                self.reach,
                sk.joints(),
                &self.start,
                pose,
            ),
            (s2.max(0.0) / self.total_w).sqrt() / self.reach,
        )
    }

    pub(super) fn genetic(&mut self, sk: &Skeleton, params: &SolveParams) -> usize {
        // Whether the search is taken is known only at its end: its records (after any of an
        // earlier run, before a restart) and its trace are kept until then.
        self.rec.hold = true;
        let (recorded, traced) = (self.rec.iterations.len(), self.trace.as_ref().map(Vec::len));
        let joints = sk.joints();
        let n = sk.len();
        let size = params.population.max(4);
        let elite = (size / 8).max(1);
        let mut rng = SplitMix64::new(SEED);
        let mut ga = std::mem::take(&mut self.ga);
        // Per joint: the turn that moves its subtree's effectors by the RMS distance is about
        // that distance over the joint's lever (the longest path below it), so a joint's
        // mutation is scaled by reach / lever; a joint with no target below it never moves.
        ga.gain.clear();
        ga.gain.resize(n, 0.0);
        let mut below = vec![0.0f64; n];
        for c in (0..n).rev() {
            below[c] += joints[c].length;
            if let Some(p) = sk.parents()[c] {
                below[p] = below[p].max(below[c]);
            }
        }
        for c in 0..n {
            let (lo, hi) = self.range[c];
            if lo < hi && below[c] > 0.0 {
                ga.gain[c] = (self.reach / below[c]).min(1e6) / (1.0 + joints[c].stiffness);
            }
        }
        // The first generation: the start pose, and mutants of it.
        let (e0, d0) = self.fitness(sk, &mut ga.fk, &self.angles);
        let mut factor: f64 = 1.0;
        let sigma_of = |d: f64, f: f64| (d * f).clamp(1e-15, 0.5);
        ga.poses.clear();
        ga.errs.clear();
        ga.dist.clear();
        ga.poses.extend_from_slice(&self.angles);
        ga.errs.push(e0);
        ga.dist.push(d0);
        let sigma = sigma_of(d0, factor);
        for _ in 1..size {
            let at = ga.poses.len();
            for c in 0..n {
                let x = self.angles[c] + rng.normal() * sigma * ga.gain[c];
                ga.poses.push(clamp_joint(&joints[c], x));
            }
            let (e, d) = self.fitness(sk, &mut ga.fk, &ga.poses[at..]);
            ga.errs.push(e);
            ga.dist.push(d);
        }
        let mut iterations = 0;
        let mut sigma = sigma_of(d0, factor);
        let mut best_err = e0;
        let mut best_dist = d0;
        let mut stall = 0;
        // Generation 1 is the population just made; each later one is bred from the last.
        loop {
            if !self.unmet(&self.fk, params)
                || iterations >= params.max_iterations
                || stall >= STALL
            {
                break;
            }
            iterations += 1;
            self.mark();
            if iterations > 1 {
                // Adapt the mutation: wider after a gain, narrower after none.
                factor = if stall == 0 {
                    (factor * 1.5).min(4.0)
                } else {
                    (factor * 0.7).max(1e-6)
                };
                sigma = sigma_of(best_dist, factor);
                // The start pose (slot 0), the elite, then children.
                ga.next.clear();
                ga.next.extend_from_slice(&self.start);
                let mut kept = vec![0usize];
                for &i in ga.order.iter().filter(|&&i| i != 0).take(elite) {
                    ga.next.extend_from_slice(&ga.poses[i * n..(i + 1) * n]);
                    kept.push(i);
                }
                let best = ga.order[0];
                let mut child = 0usize;
                while ga.next.len() < size * n {
                    let pick = |rng: &mut SplitMix64| {
                        let (a, b) = (rng.below(size), rng.below(size));
                        if ga.errs[a] <= ga.errs[b] { a } else { b }
                    };
                    let (p, q) = (pick(&mut rng), pick(&mut rng));
                    // Every other child is the best pose moved by the difference of the two
                    // parents (a differential step: the population's own spread sets its
                    // length, long along the flat directions where the poses differ most).
                    let differential = child % 2 == 1;
                    child += 1;
                    for c in 0..n {
                        let (a, b) = (ga.poses[p * n + c], ga.poses[q * n + c]);
                        let x = if differential {
                            ga.poses[best * n + c] + DIFFERENTIAL * (a - b)
                        } else {
                            let u = -BLEND + (1.0 + 2.0 * BLEND) * rng.unit();
                            a + u * (b - a) + rng.normal() * sigma * ga.gain[c]
                        };
                        ga.next.push(clamp_joint(&joints[c], x));
                    }
                }
                // Kept poses keep their scores; children are evaluated.
                let mut errs = Vec::with_capacity(size);
                let mut dist = Vec::with_capacity(size);
                for &i in &kept {
                    errs.push(ga.errs[i]);
                    dist.push(ga.dist[i]);
                }
                for s in kept.len()..size {
                    let (e, d) = self.fitness(sk, &mut ga.fk, &ga.next[s * n..(s + 1) * n]);
                    errs.push(e);
                    dist.push(d);
                }
                std::mem::swap(&mut ga.poses, &mut ga.next);
                ga.errs = errs;
                ga.dist = dist;
            }
            // Rank: best first, ties by index (deterministic).
            ga.order.clear();
            ga.order.extend(0..size);
            crate::solve::rank_by(&mut ga.order, &ga.errs);
            let best = ga.order[0];
            if ga.errs[best] < best_err * (1.0 - 1e-9) {
                stall = 0;
            } else {
                stall += 1;
            }
            best_err = best_err.min(ga.errs[best]);
            best_dist = ga.dist[best];
            // The best pose is the solve's pose, as a step from the last one: `last + (best -
            // last)` (within a rounding of the best), so that its recorded step replays it
            // exactly however far it jumped.
            for (c, a) in self.angles.iter_mut().enumerate() {
                let b = ga.poses[best * n + c];
                *a = clamp_joint(&joints[c], *a + (b - *a));
                ga.poses[best * n + c] = *a;
            }
            self.fk.run(sk, &self.angles, directions);
            // Among obstacles, as far along the straight way to the best as the fence lets.
            if self
                .fence
                .keep_free(sk, &self.last_pose, &mut self.angles, &mut self.fk)
            {
                ga.poses[best * n..(best + 1) * n].copy_from_slice(&self.angles);
                let (e, d) = self.fitness(sk, &mut ga.fk, &self.angles);
                (ga.errs[best], ga.dist[best]) = (e, d);
                best_err = best_err.min(e);
                best_dist = d;
            }
            let worst = self.worst(&self.fk.tip);
            if let Some(t) = &mut self.trace {
                t.push(worst);
            }
            if self.rec.on {
                let d = Detail::Genetic(GeneticDetail {
                    population: (ga.order.iter().take(GeneticDetail::RECORDED))
                        .map(|&i| ga.poses[i * n..(i + 1) * n].to_vec())
                        .collect(),
                    errs: (ga.order.iter().take(GeneticDetail::RECORDED))
                        .map(|&i| ga.errs[i])
                        .collect(),
                    sigma,
                });
                self.log(sk, true, d);
            }
        }
        self.ga = ga;
        // A search that gained less than SETTLE_PX of RMS distance is not taken: the pose
        // stays where it was and the solve counts as none (nothing recorded), so with the
        // targets held still the pose stays still.
        let s2 = self.sq_sum(&self.fk);
        let from = d0 * self.reach;
        if iterations > 0 && from - rms(s2, self.total_w) < SETTLE_PX.max(MIN_GAIN * from) {
            self.angles.clone_from(&self.start);
            self.fk.run(sk, &self.angles, directions);
            self.rec.iterations.truncate(recorded);
            if let (Some(t), Some(n)) = (&mut self.trace, traced) {
                t.truncate(n);
            }
            return 0;
        }
        iterations
    }
}
