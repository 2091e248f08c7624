//! ros_control's controllers for braco, configured by the ROS controller YAML unchanged.
//!
//! - [`pid::Pid`]: control_toolbox's PID, time passed in.
//! - [`config::ControllerConfig`]: the YAML (`arm_model: {joint1_position_controller: {type,
//!   joint, pid: {p, i, d}}}`), checked with errors that name the controller and the line.
//! - [`ControllerManager`]: the controllers of one robot as plain Rust: feed it each hardware
//!   state, get the efforts back.
//! - [`node`]: the `controller_manager` node that runs it over Zenoh.
//!
//! - [`trajectory`]: the splines of ros_controllers' joint_trajectory_controller.
//!
//! Types: `joint_state_controller/JointStateController`,
//! `effort_controllers/JointPositionController`, `effort_controllers/JointVelocityController`,
//! `effort_controllers/JointEffortController`, `effort_controllers/JointTrajectoryController`
//! (`joints`, `gains: {<joint>: {p, i, d}}`, `constraints: {goal_time,
//! stopped_velocity_tolerance, <joint>: {trajectory, goal}}`), and
//! `position_controllers/JointPositionController` (the command goes to the joint's position
//! interface, `P/hardware/position`, where the simulator's drive servo holds it).

pub mod config;
mod manager;
pub mod node;
pub mod pid;
pub mod step_response;
pub mod trajectory;

pub use manager::{CommandError, ControllerManager, Output, StateMismatch};
