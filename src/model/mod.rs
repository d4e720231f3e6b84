//! The model: a body of bones. A base point and a tree of bones (name, parent, length, angle
//! relative to the parent, limits, stiffness), some of whose tips are effectors with weights.
//! A chain is the skeleton whose bones are one branch, built by [`Skeleton::from_joints`] or
//! [`Skeleton::straight`] (its bones numbered base to tip). Forward kinematics,
//! angles, limits and their checks are written once, here; nothing here draws or reads files.

mod build;
mod chain;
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
pub use obstacle::{Against, Collision, Gap, Obstacle, segment_gap};
pub(crate) use obstacle::{TOUCH, gaps_below, margin, nearest_gaps, share_joint, short};
pub use skeleton::{Effector, Skeleton};
pub(crate) use skeleton::{Kinematics, std_directions};
pub use spec::{BoneSpec, check_weight, name_list, valid_name};
pub(crate) use sweep::{BROAD, Sweep};
