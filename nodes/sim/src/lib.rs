//! braco's simulator: rapier multibody physics of any URDF arm — what Gazebo and
//! `gazebo_ros_control` did for the paper's arm.
//!
//! [`Sim`] builds one rapier multibody (reduced coordinates: no drift along a chain) from a
//! [`braco_robot::Robot`]: masses and inertias with their frames, joint origins and axes,
//! position limits, URDF `<dynamics damping friction>`, gravity, a fixed base, and collision
//! shapes against a ground plane. Time is passed in by steps of `dt`: nothing here reads a
//! clock, so runs are deterministic and can go as fast as the CPU allows.
//!
//! Links on fixed joints are folded into their parent's body (their mass and inertia added
//! by the parallel axis theorem, their shapes attached to it), as Gazebo's URDF import
//! does: the multibody has one link per moving body, and a step costs less. Their poses
//! still come out, from their body's pose and the fixed offset.
//!
//! The effort interface follows ros_control: [`Sim::set_efforts`] takes N·m (N for prismatic
//! joints); each step the efforts are saturated as `EffortJointSaturationHandle` and the
//! soft limits do it (|τ| ≤ effort limit; no push further past a position limit; none in the
//! direction of motion above the velocity limit), then applied as a torque pair on the child
//! and parent links (rapier has no generalized-force API).
//!
//! No rapier or glam type leaves this crate: poses come out as nalgebra isometries.
//!
//! ```
//! use braco_sim::{Sim, SimConfig};
//! let robot = braco_robot::Robot::builtin("arm_model").unwrap();
//! let mut sim = Sim::new(&robot, SimConfig::default()).unwrap();
//! for _ in 0..100 { sim.step(); }
//! assert!((sim.time() - 0.1).abs() < 1e-12);
//! ```

pub mod node;
mod world;

pub use world::{Sim, SimConfig, SimError, STANDARD_GRAVITY};
