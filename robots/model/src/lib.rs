//! Robot descriptions for braco: load a URDF or xacro file into a checked [`Robot`].
//!
//! - URDF is parsed by `urdf-rs`; xacro is expanded by the pure-Rust `xacro-rs` (no ROS, no
//!   Python): properties, macros with parameters, `${}` math, includes, conditionals,
//!   `$(arg)` and `$(find pkg)`.
//! - `package://pkg/...` and `$(find pkg)` resolve through a [`SearchPath`]: the folders in
//!   `$BRACO_ROBOT_PATH` (like `ROS_PACKAGE_PATH`) plus the built-in robots.
//! - What urdf-rs drops is read here too: `<transmission>` and the `gazebo_ros_control`
//!   plugin's `robotNamespace`.
//! - STL meshes are read, checked closed, scaled, and their mass properties computed.
//! - [`Robot::validate`] runs on every load: one root, a tree, parents exist, positive
//!   masses, physical inertias, `lower ≤ upper`, non-zero axes, meshes present. Each
//!   [`Problem`] names the file, the line, the element and the fix.
//!
//! This crate knows nothing of Zenoh or physics: kinematics is `braco-kinematics`, physics
//! is `braco-sim`.
//!
//! ```
//! let robot = braco_robot::Robot::builtin("arm_model").unwrap();
//! assert_eq!(robot.movable_joint_names(), ["base_to_00", "00_to_01", "01_to_02"]);
//! ```

mod builtin;
mod error;
mod extras;
mod load;
pub mod mesh;
mod model;
mod validate;

pub use builtin::{builtin_names, BUILTIN_ROBOTS};
pub use error::{Problem, RobotError};
pub use extras::{GazeboRosControl, Transmission};
pub use load::{expand_xacro, SearchPath};
pub use mesh::TriMesh;
pub use model::*;
