//! Forward and inverse kinematics of serial arms: pure Rust, `f64`, SI units, no Zenoh.
//!
//! - [`Chain`]: the movable joints from a robot's root to a tip link (fixed joints folded
//!   in). [`Chain::fk`] and [`Chain::jacobian_into`] do not allocate.
//! - [`link_poses`]: every link's pose for a joint vector (the whole tree, mimic joints too).
//! - [`dh`]: the chain's Denavit–Hartenberg table, standard and modified, extracted from the
//!   joint axes.
//! - [`ik`]: a geometric solver for yaw–pitch–pitch arms like `arm_model` (every branch),
//!   and a numerical damped-least-squares solver for any chain, with restarts; [`ik6`]: the
//!   closed form of 6-DOF arms with a spherical wrist or three parallel axes (UR), every
//!   branch. [`ik::Solver`] picks the one a chain takes and orders the answers by the motion
//!   from the current joints. Every answer is checked by FK before it is returned.
//!
//! ```
//! use braco_kinematics::Chain;
//! let robot = braco_robot::Robot::builtin("arm_model").unwrap();
//! let chain = Chain::new(&robot, None).unwrap();
//! let tip = chain.fk(&[0.0, 0.0, 0.0]).unwrap();
//! assert!((tip.translation.vector.z - 3.2).abs() < 1e-12); // 0.5 + 0.5 + 0.4 + 1.0 + 0.8
//! ```

mod chain;
pub mod dh;
mod error;
mod gravity;
pub mod ik;
pub mod ik6;
mod lanes;
mod solution;
mod tree;

pub use chain::{Chain, ChainJoint, ChainJointKind};
pub use error::{JointOrderError, KinematicsError};
pub use gravity::gravity_torques;
pub use tree::link_poses;

/// Angle error of a rotation, rad: the angle of `a⁻¹ b`.
pub fn rotation_error(a: &nalgebra::UnitQuaternion<f64>, b: &nalgebra::UnitQuaternion<f64>) -> f64 {
    a.angle_to(b)
}

/// Wraps an angle to (−π, π], rad (ROS's `angles::normalize_angle`).
pub fn normalize_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r <= -PI {
        r + TAU
    } else {
        r
    }
}
