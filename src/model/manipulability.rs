//! How well an effector can move: its manipulability ellipse, the velocities that joint speeds
//! of unit norm give it. For effector `e`, `J_e` is its 2 x n block of the Jacobian (a joint
//! `c` on its path moves it by `perp(p - start_c)` pixels per radian, any other not at all);
//! `J_e J_e^T = U diag(s^2) U^T`, and the ellipse has the semi-axes `s_max` along `U`'s first
//! column and `s_min` across it. At a singularity (a straight path) `s_min` is 0: the ellipse
//! is a line, the effector cannot move along the path.

use glam::DVec2;

use super::skeleton::Skeleton;

/// An effector's manipulability ellipse (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Manipulability {
    /// Where the effector is.
    pub at: DVec2,
    /// The major axis' unit direction (the minor one is across it).
    pub axis: DVec2,
    /// `s_max` and `s_min`, pixels per radian.
    pub sigma: [f64; 2],
}

impl Manipulability {
    /// `s_max / s_min`: 1 for a circle, infinite at a singularity.
    pub fn condition(&self) -> f64 {
        if self.sigma[1] > 0.0 {
            self.sigma[0] / self.sigma[1]
        } else {
            f64::INFINITY
        }
    }
}

impl Skeleton {
    /// Every effector's manipulability in the current pose, in [`Skeleton::effectors`] order.
    pub fn manipulability(&self) -> Vec<Manipulability> {
        let (start, tip) = self.bone_positions();
        self.effectors()
            .iter()
            .map(|e| {
                let p = tip[e.bone];
                let (mut a, mut b, mut d) = (0.0, 0.0, 0.0);
                let mut c = Some(e.bone);
                while let Some(k) = c {
                    let r = p - start[k];
                    let col = DVec2::new(-r.y, r.x);
                    a += col.x * col.x;
                    b += col.x * col.y;
                    d += col.y * col.y;
                    c = self.parents()[k];
                }
                // The eigenvalues of [[a, b], [b, d]], largest first, and its first eigenvector.
                let mean = 0.5 * (a + d);
                let disc = (0.25 * (a - d) * (a - d) + b * b).sqrt();
                let (l1, l2) = (mean + disc, (mean - disc).max(0.0));
                let theta = 0.5 * (2.0 * b).atan2(a - d);
                Manipulability {
                    at: p,
                    axis: DVec2::new(theta.cos(), theta.sin()),
                    sigma: [l1.sqrt(), l2.sqrt()],
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_chain_is_singular_and_a_right_angle_is_not() {
        let straight = Skeleton::straight(DVec2::ZERO, 3, 100.0).unwrap();
        let m = straight.manipulability()[0];
        assert!(m.sigma[1] < 1e-9 && m.condition() > 1e9, "{m:?}");
        // Across the chain: a unit speed of every joint moves the tip 100 + 200 + 300 px.
        assert!(
            (m.sigma[0] - (100f64.powi(2) + 200f64.powi(2) + 300f64.powi(2)).sqrt()).abs() < 1e-9
        );
        assert!(
            m.axis.x.abs() < 1e-12,
            "the major axis across the line: {m:?}"
        );
        let mut bent = Skeleton::straight(DVec2::ZERO, 2, 100.0).unwrap();
        bent.set_angles(&[0.0, std::f64::consts::FRAC_PI_2])
            .unwrap();
        let m = bent.manipulability()[0];
        // J = [[-100, -100], [100, 0]]: J J^T = [[20000, -10000], [-10000, 10000]].
        let (tr, det) = (30000.0, 20000.0 * 10000.0 - 10000f64.powi(2));
        let l1 = 0.5 * tr + (0.25 * tr * tr - det).sqrt();
        assert!((m.sigma[0] - l1.sqrt()).abs() < 1e-9, "{m:?}");
        assert!((m.sigma[0] * m.sigma[1] - det.sqrt()).abs() < 1e-6, "{m:?}");
    }
}
