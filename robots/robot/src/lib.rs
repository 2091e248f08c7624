//! Robot descriptions for braco: load a URDF or xacro file into a checked [`Robot`].
//!
//! - URDF is parsed by `urdf-rs`; xacro is expanded by the pure-Rust `xacro-rs` (no ROS, no
//!   Python): properties, macros with parameters, `${}` math, includes, conditionals,
//!   `$(arg)` and `$(find pkg)`.
//! - `package://pkg/...` and `$(find pkg)` resolve through a [`SearchPath`]: the folders in
//!   `$BRACO_ROBOT_PATH` (like `ROS_PACKAGE_PATH`) plus the built-in robots.
//! - What urdf-rs drops is read here too: `<transmission>`, `<ros2_control>` and the
//!   `gazebo_ros_control` plugin's namespace and parameters.
//! - Meshes (STL, COLLADA, OBJ, through `mesh-loader`) are read, scaled, checked closed, and
//!   keep their materials' colours.
//! - Checks run on every load; each [`Problem`] names the file, the line, the element, the
//!   fix, and what it [`Stops`]: a broken tree stops everything, a massless moving link
//!   only the simulator, an open mesh nothing (a warning in [`Robot::warnings`]).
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
pub use error::{Problem, RobotError, Stops};
pub use extras::{GazeboRosControl, Ros2Control, Ros2ControlJoint, Transmission};
pub use load::{expand_xacro, PackageNotFound, SearchPath};
pub use mesh::{MeshError, MeshFile, MeshFormat, MeshPart, TriMesh};
pub use model::*;
