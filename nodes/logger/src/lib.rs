//! The logger node: the arm, its path and its plots in the rerun viewer, live or in a file.
//!
//! What Gazebo's window, rviz and rqt_plot were in the paper's course. The node subscribes
//! to everything under each robot namespace it is given (`P/**`), picks the topics it
//! knows by their key, and logs them to one rerun recording on the `sim_time` timeline
//! (seconds, from the messages' stamps):
//!
//! ```text
//! P/robot/<root>/<link>/…/<link>     one entity per link, nested as the URDF tree;
//!                                    Transform3D from P/tf (or FK of P/joint_states)
//! P/robot/…/<link>/visual_<i>        the link's visuals: meshes, boxes, cylinders, spheres
//! P/ee/path                          LineStrips3D: where the end effector has been
//! P/ee/goal, P/ee/reached            Points3D: the last goal, where the last motion ended
//! P/joints/position/<joint>          Scalars: rad or m        (P/joint_states)
//! P/joints/velocity/<joint>          Scalars: rad/s or m/s    (P/joint_states)
//! P/joints/effort/<joint>            Scalars: N·m or N        (P/joint_states)
//! P/joints/setpoint/<joint>          Scalars: rad or m        (P/<controller>/state)
//! P/step_response/<controller>/<x>   Scalars: rise_time, overshoot, settling_time, steady_state_error
//! P/log                              TextLog: P/rosout, goals, results, step responses, bad input
//! ```
//!
//! `P` is the namespace with `/` as the entity separator (`lab/alice` → `lab/alice/…`), so
//! several robots share one recording and one 3D view: the classroom view. A default
//! [`blueprint`] lays out the 3D view and the plots.
//!
//! - [`scene`]: the robot's entity tree, visuals and link transforms (plain functions of a
//!   [`braco_robot::Robot`]);
//! - [`viewer`]: where the recording goes (`--spawn`, `--connect URL`, `--save FILE`), with
//!   retries when a viewer is not there;
//! - [`node`]: the Zenoh side, a thin loop that decodes and hands messages to [`scene`];
//! - [`web`]: rerun's web viewer (the same version, prebuilt, in the binary), for a page
//!   served by braco itself (`braco teach`).
//!
//! The `rerun` crate is large (a cold build takes minutes): only this crate depends on it.

pub mod blueprint;
pub mod node;
pub mod scene;
pub mod viewer;
pub mod web;

pub use node::{spawn, LoggerConfig};
pub use viewer::{Serve, Sinks, ViewerError};

/// The timeline every message is logged on: simulated seconds, from the messages' stamps.
pub const TIMELINE: &str = "sim_time";

/// The rerun application id of braco recordings.
pub const APPLICATION_ID: &str = "braco";

/// The entity path of a namespace: `lab/alice/arm_model` → `/lab/alice/arm_model`.
pub fn entity_root(namespace: &str) -> String {
    format!("/{}", namespace.trim_matches('/'))
}
