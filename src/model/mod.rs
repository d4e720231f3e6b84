//! The model: a body of bones. A base point and a tree of bones (name, parent, length, angle
//! relative to the parent, limits, stiffness), some of whose tips are effectors with weights.
//! A chain is the skeleton whose bones are one branch, built by [`Skeleton::from_joints`] or
//! [`Skeleton::straight`] (its bones numbered base to tip). Forward kinematics,
//! angles, limits and their checks are written once, here; nothing here draws or reads files.

mod build;
mod chain;
#[cfg(feature = "scripts")]
pub(crate) use chain::SLID_REACH;
#[cfg(feature = "app")]
mod edit;
mod joint;
mod manipulability;
mod obstacle;
mod skeleton;
mod spec;
mod sweep;
mod variables;

pub use build::PlainBody;
#[cfg(feature = "scripts")]
pub(crate) use joint::shown_degrees;
#[cfg(feature = "render")]
pub(crate) use joint::walk;
pub use joint::{Joint, Limits, Slide, effector_of, wrap_angle, wrap_degrees};
pub(crate) use joint::{check_point, wrap};
pub use manipulability::Manipulability;
#[cfg(feature = "render")]
pub(crate) use obstacle::gaps_below;
pub use obstacle::{Against, Collision, Gap, Obstacle, segment_gap};
pub(crate) use obstacle::{TOUCH, margin, nearest_gaps, share_joint, short};
pub use skeleton::{Effector, Skeleton};

/// Sorts `idx` by `values[i]`, lowest first (`f64::total_cmp`), ties by index: every ranking
/// of the crate through one sort (one copy of the sort's code in the page's module, which
/// ranks its bench's times with it too).
///
/// ```
/// let mut idx = vec![0, 1, 2];
/// ikchain::rank_by(&mut idx, &[3.0, 1.0, 3.0]);
/// assert_eq!(idx, [1, 0, 2]);
/// ```
#[inline(never)]
pub fn rank_by(idx: &mut [usize], values: &[f64]) {
    sort_indices(idx, &|&a, &b| {
        values[a].total_cmp(&values[b]).then(a.cmp(&b))
    });
}

/// Sorts `idx` (stably) by `cmp`: the one copy of the sort's code, for [`rank_by`] and the
/// bones' names alike.
#[inline(never)]
pub(crate) fn sort_indices(idx: &mut [usize], cmp: &dyn Fn(&usize, &usize) -> std::cmp::Ordering) {
    idx.sort_by(cmp);
}
pub(crate) use skeleton::{Kinematics, std_directions};
pub use spec::{BoneSpec, check_weight, name_list, valid_name};
pub(crate) use sweep::{BROAD, Sweep};
