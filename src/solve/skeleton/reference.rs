//! The reference forms the O(n) gradient is tested against: `err` and its gradient by forward
//! kinematics from scratch.

use super::*;

/// The gradient method's `err` for arbitrary angles (canonical order), with `start` the pose
/// at the start of the solve and one target per effector (`None`: free). The reference form:
/// forward kinematics from scratch.
pub fn skeleton_objective(
    sk: &Skeleton,
    angles: &[f64],
    start: &[f64],
    targets: &[Option<DVec2>],
) -> f64 {
    let mut fk = Kinematics::default();
    fk.run(sk, angles, crate::model::std_directions);
    let (mut s2, mut w) = (0.0, 0.0);
    for (e, t) in sk.effectors().iter().zip(targets) {
        if let Some(t) = t {
            s2 += e.weight * (fk.tip[e.bone] - *t).length_squared();
            w += e.weight;
        }
    }
    let d = if w > 0.0 { (s2 / w).sqrt() } else { 0.0 };
    err(d, sk.reach(), sk.joints(), start, angles)
}

/// [`skeleton_objective`] of a body whose first effector has `target` (a chain's only one).
pub fn objective_of(chain: &Skeleton, angles: &[f64], start: &[f64], target: DVec2) -> f64 {
    let mut targets = vec![None; chain.effectors().len()];
    targets[0] = Some(target);
    skeleton_objective(chain, angles, start, &targets)
}

/// The gradient method's gradient in its naive O(n^2) form: for each bone, `err` with its angle
/// `± probe`, each by forward kinematics from scratch. The O(n) solver is tested against it.
pub fn reference_skeleton_gradient(
    sk: &Skeleton,
    angles: &[f64],
    start: &[f64],
    targets: &[Option<DVec2>],
    probe: f64,
) -> Vec<f64> {
    let mut a = angles.to_vec();
    (0..angles.len())
        .map(|i| {
            a[i] = angles[i] + probe;
            let plus = skeleton_objective(sk, &a, start, targets);
            a[i] = angles[i] - probe;
            let minus = skeleton_objective(sk, &a, start, targets);
            a[i] = angles[i];
            plus - minus
        })
        .collect()
}

impl SolveState {
    /// The O(n) gradient of `err` at the skeleton's current pose toward `targets` (the start
    /// pose being the current one), as the gradient solver computes it; for tests and benches.
    pub(crate) fn gradient_at(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
        probe: f64,
    ) -> Result<Vec<f64>, Error> {
        if targets.len() != sk.effectors().len() {
            return Err(Error::CountMismatch {
                what: "targets".into(),
                expected: sk.effectors().len(),
                got: targets.len(),
            });
        }
        self.act.clear();
        for (i, (t, e)) in targets.iter().zip(sk.effectors()).enumerate() {
            if let Some(t) = *t {
                self.act.push(Active {
                    bone: e.bone,
                    weight: e.weight,
                    target: t,
                    eff: i,
                    angle: false,
                    theta: 0.0,
                });
            }
        }
        self.act.sort_by_key(|a| a.bone);
        self.angled = false;
        self.begin(sk);
        if self.act.is_empty() {
            return Ok(vec![0.0; sk.len()]);
        }
        self.compute_gradient(sk, probe);
        Ok(self.grad.clone())
    }

    /// Loads the skeleton's pose and `targets` (one per effector, `None`: free) as the start of
    /// a gradient solve whose iterations [`Solver::gradient_iterate`] takes one by
    /// one (for the per-iteration bench and tests); the skeleton is not changed.
    pub(crate) fn prepare_gradient(
        &mut self,
        sk: &Skeleton,
        targets: &[Option<DVec2>],
    ) -> Result<(), Error> {
        self.gradient_at(sk, targets, 0.0)?;
        self.obj = if self.act.is_empty() {
            0.0
        } else {
            self.err_of(self.sq_sum(&self.fk), sk.joints(), &self.angles)
        };
        self.small = 0;
        self.aim_paths(sk);
        Ok(())
    }

    /// Moves the targets of the prepared solve (the same effectors targeted as in
    /// [`Self::prepare_gradient`]; others are ignored), keeping the pose, the start pose and
    /// the steps so far.
    pub(crate) fn retarget_gradient(&mut self, sk: &Skeleton, targets: &[Option<DVec2>]) {
        for a in &mut self.act {
            if let Some(Some(t)) = targets.get(a.eff) {
                a.target = *t;
            }
        }
        self.aim_paths(sk);
        self.obj = self.err_of(self.sq_sum(&self.fk), sk.joints(), &self.angles);
    }

    /// The O(n) gradient at the prepared pose, relative to the prepared start pose.
    pub(crate) fn prepared_gradient(&mut self, sk: &Skeleton, probe: f64) -> Vec<f64> {
        if self.act.is_empty() || self.angles.len() != sk.len() || self.range.len() != sk.len() {
            return vec![0.0; sk.len()];
        }
        self.compute_gradient(sk, probe);
        self.grad.clone()
    }

    /// `err` at the prepared pose.
    pub(crate) fn prepared_objective(&self) -> f64 {
        self.obj
    }

    /// One gradient iteration of the prepared solve; false when the solve would end there.
    /// [`Solver::prepared_angles`] holds the pose.
    pub(crate) fn gradient_iterate(&mut self, sk: &Skeleton, params: &SolveParams) -> bool {
        if self.act.is_empty() || self.angles.len() != sk.len() || self.range.len() != sk.len() {
            return false;
        }
        self.gradient_step(sk, params)
    }

    /// The pose of the prepared gradient solve (canonical order, radians).
    pub(crate) fn prepared_angles(&self) -> &[f64] {
        &self.angles
    }
}
