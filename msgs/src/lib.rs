//! braco's message types, their typed topic names, and the codecs that put them on the wire.
//!
//! The types mirror the ROS messages a student knows (`sensor_msgs/JointState`,
//! `std_msgs/Float64`, `geometry_msgs/Pose`, `control_msgs/JointControllerState`, …), with
//! SI units, radians and `f64` throughout. Every `stamp` is **simulated time in seconds**
//! (the simulator owns the clock).
//!
//! **World frame**: right-handed, z up, gravity along −z, origin at the robot's root link.
//! Quaternions are `[x, y, z, w]`, as in ROS.
//!
//! # Wire formats
//! - [`Format::Postcard`]: the default for Rust publishers, tagged with the Zenoh encoding
//!   `application/postcard` and the message type's name as its schema (`…;JointState`).
//!   `msgs/python/braco_msgs.py` reads and writes it byte for byte.
//! - [`Format::Json`]: `application/json`; what a five-line Python script sends. Every
//!   decoder accepts it, and untagged text that parses as JSON; a [`Float64`] also takes a
//!   bare number (`0.5`).
//!
//! This crate knows nothing of Zenoh: encodings are passed in as strings, so it can be used
//! (and tested) anywhere.
//!
//! ```
//! use braco_msgs::{Float64, Format, Message};
//! let bytes = Float64 { data: 0.5 }.encode(Format::Postcard);
//! assert_eq!(Float64::decode(&bytes, Some("application/postcard;Float64")).unwrap().data, 0.5);
//! assert_eq!(Float64::decode(b"0.5", None).unwrap().data, 0.5);
//! ```

mod codec;
mod name;
mod types;

pub mod classroom;
pub mod graph;
pub mod registry;
pub mod ros2;

pub use codec::{parse_name, DecodeError, Format, Message, UnknownName, JSON_ENCODING, POSTCARD_ENCODING};
pub use name::{validate as validate_name, NameError, Namespace, Service, Topic, RESERVED_CHUNK};
pub use types::*;

/// The topics of the architecture, relative to a robot's namespace.
///
/// A node resolves them against its namespace ([`Topic::key`]: `arm_model/joint_states`);
/// nobody formats a key by hand.
pub mod topics {
    use crate::*;

    /// Every joint's state, at the joint_state_controller's `publish_rate`.
    pub const JOINT_STATES: Topic<JointState> = Topic::fixed("joint_states");
    /// The hardware interface's joint state, every physics step (simulator → controllers).
    pub const HARDWARE_STATE: Topic<JointState> = Topic::fixed("hardware/state");
    /// Efforts to apply (controllers → simulator).
    pub const HARDWARE_EFFORT: Topic<JointEfforts> = Topic::fixed("hardware/effort");
    /// Positions to hold (position controllers → simulator).
    pub const HARDWARE_POSITION: Topic<JointPositions> = Topic::fixed("hardware/position");
    /// Every link's pose in the world frame.
    pub const TF: Topic<LinkPoses> = Topic::fixed("tf");
    /// Simulated time.
    pub const CLOCK: Topic<Clock> = Topic::fixed("clock");
    /// Joint-space goals for the FK node.
    pub const FK_GOAL: Topic<JointGoal> = Topic::fixed("fk/goal");
    /// Results of FK goals.
    pub const FK_RESULT: Topic<MotionResult> = Topic::fixed("fk/result");
    /// Task-space goals for the IK node.
    pub const IK_GOAL: Topic<PoseGoal> = Topic::fixed("ik/goal");
    /// Results of IK goals.
    pub const IK_RESULT: Topic<MotionResult> = Topic::fixed("ik/result");
    /// The end effector's pose, from FK of the joint states.
    pub const EE_POSE: Topic<PoseStamped> = Topic::fixed("ee_pose");
    /// Log lines and reports of bad input, from every node (ROS's `/rosout`).
    pub const ROSOUT: Topic<Log> = Topic::fixed("rosout");
    /// The obstacles the kinematics node plans around, on every change and once a second.
    pub const SCENE: Topic<PlanningScene> = Topic::fixed("scene");
    /// Planning goals: plan around the scene, then carry the plan out.
    pub const PLAN_GOAL: Topic<PlanGoal> = Topic::fixed("plan/goal");
    /// Results of planning goals.
    pub const PLAN_RESULT: Topic<PlanResult> = Topic::fixed("plan/result");
    /// Resolved-rate goals (the Jacobian assignment's node): a tip velocity held for a time.
    pub const VELOCITY_GOAL: Topic<VelocityGoal> = Topic::fixed("velocity/goal");
    /// Results of resolved-rate goals.
    pub const VELOCITY_RESULT: Topic<MotionResult> = Topic::fixed("velocity/result");
    /// The emergency stop (`true` stops, `false` releases): an arm's own `P/estop`, and the
    /// same leaf under a namespace's first chunk for a whole classroom (`lab/estop`).
    pub const ESTOP: Topic<Bool> = Topic::fixed("estop");

    /// `<controller>/command`: a controller's setpoint.
    pub fn controller_command(controller: &str) -> Result<Topic<Float64>, NameError> {
        Topic::under(controller, "command")
    }
    /// `<controller>/step_response`: how a position controller answered its last command.
    pub fn controller_step_response(controller: &str) -> Result<Topic<StepResponse>, NameError> {
        Topic::under(controller, "step_response")
    }
    /// `<controller>/command` of a trajectory controller: the trajectory to follow.
    pub fn trajectory_command(controller: &str) -> Result<Topic<JointTrajectory>, NameError> {
        Topic::under(controller, "command")
    }
    /// `<controller>/result`: how a trajectory ended (ROS's follow_joint_trajectory result).
    pub fn trajectory_result(controller: &str) -> Result<Topic<MotionResult>, NameError> {
        Topic::under(controller, "result")
    }
    /// `<controller>/state`: a controller's state.
    pub fn controller_state(controller: &str) -> Result<Topic<JointControllerState>, NameError> {
        Topic::under(controller, "state")
    }

    /// Whether `name` (relative to a namespace) is one of the 1 kHz streams between the
    /// simulator and its controllers: `hardware/state`, `hardware/effort`,
    /// `hardware/position` and `clock` (what a recording may leave out, and a viewer skips).
    pub fn is_hardware(name: &str) -> bool {
        [HARDWARE_STATE.name(), HARDWARE_EFFORT.name(), HARDWARE_POSITION.name(), CLOCK.name()].contains(&name)
    }

    /// What a viewer of many arms (a classroom's logger) subscribes to in each namespace:
    /// what it draws, not the 1 kHz `hardware/*` and `clock`. Controllers' states match
    /// `…controller/state` (ROS names them so); a controller named otherwise is not drawn.
    pub fn drawn(ns: &Namespace) -> Vec<String> {
        const DRAWN: &[&str] = &[
            "joint_states",
            "tf",
            "rosout",
            "fk/*",
            "ik/*",
            "scene",
            "plan/*",
            "$*controller/state",
            "$*controller/*/state",
            "$*controller/result",
            "$*controller/step_response",
        ];
        DRAWN.iter().map(|t| crate::name::join(ns.as_str(), t)).collect()
    }

    /// Every emergency-stop key an arm in `ns` obeys, as full keys: [`ESTOP`] under the
    /// namespace's first chunk, so that one key stops a whole classroom
    /// (`lab/alice/arm_model` → `lab/estop`), and the arm's own `P/estop` (the one a student
    /// may write in a classroom, where `lab/estop` is the teacher's); once when they are the
    /// same key (`arm_model/estop`).
    ///
    /// ```
    /// use braco_msgs::{topics, Namespace};
    /// let keys = topics::estop_keys(&Namespace::new("lab/alice/arm_model").unwrap());
    /// assert_eq!(keys, ["lab/estop", "lab/alice/arm_model/estop"]);
    /// assert_eq!(topics::estop_keys(&Namespace::new("arm_model").unwrap()), ["arm_model/estop"]);
    /// ```
    pub fn estop_keys(ns: &Namespace) -> Vec<String> {
        let mut keys = vec![ESTOP.key(&ns.root())];
        let own = ESTOP.key(ns);
        if !keys.contains(&own) {
            keys.push(own);
        }
        keys
    }
}

/// The services of the architecture, relative to a robot's namespace.
pub mod services {
    use crate::*;

    /// FK of joint positions (`JointGoal` → the tip's `PoseStamped`), by the kinematics node.
    pub const FK_COMPUTE: Service<JointGoal, PoseStamped> = Service::fixed("fk/compute");
    /// Every IK solution of a target (`PoseGoal` → `MotionResult`, nearest first), by the
    /// kinematics node.
    pub const IK_SOLVE: Service<PoseGoal, MotionResult> = Service::fixed("ik/solve");
    /// The Jacobian at joint positions (`JointGoal` → `Jacobian`), by the Jacobian
    /// assignment's node.
    pub const JACOBIAN_COMPUTE: Service<JointGoal, Jacobian> = Service::fixed("jacobian/compute");
    /// A trajectory through via points (`TrajectoryGoal` → `JointTrajectory`, sampled every
    /// `dt`), by the trajectory assignment's node; nothing moves.
    pub const TRAJECTORY_COMPUTE: Service<TrajectoryGoal, JointTrajectory> = Service::fixed("trajectory/compute");
    /// Configurations (or motions) checked against the scene (`CollisionCheck` →
    /// `CollisionReport`), by the kinematics node: what a student's planner checks with.
    pub const COLLISION_CHECK: Service<CollisionCheck, CollisionReport> = Service::fixed("collision/check");
    /// A student's planner (`PlanGoal` → `PlanResult`, a path; nothing moves): the planning
    /// assignment's node, beside braco's own `plan`.
    pub const PLANNER_PLAN: Service<PlanGoal, PlanResult> = Service::fixed("planner/plan");
    /// A plan around the scene (`PlanGoal` → `PlanResult`), by the kinematics node; nothing moves.
    pub const PLAN: Service<PlanGoal, PlanResult> = Service::fixed("plan");
    /// Adds an obstacle to the scene, or replaces the one of its name; answers the scene.
    pub const SCENE_ADD: Service<SceneObject, PlanningScene> = Service::fixed("scene/add");
    /// Moves an obstacle (its `name` and `pose`); answers the scene.
    pub const SCENE_MOVE: Service<SceneObject, PlanningScene> = Service::fixed("scene/move");
    /// Removes an obstacle (its `name`); answers the scene.
    pub const SCENE_REMOVE: Service<SceneObject, PlanningScene> = Service::fixed("scene/remove");
    /// Puts the simulated arm back (positions in `joint_states` order; empty: the initial
    /// ones); answers the clock.
    pub const SIM_RESET: Service<JointGoal, Clock> = Service::fixed("sim/reset");
    /// Pauses (`true`) or resumes (`false`) the simulator; answers the clock.
    pub const SIM_PAUSE: Service<Bool, Clock> = Service::fixed("sim/pause");
    /// Steps the simulator `n` times (also while paused); answers the clock.
    pub const SIM_STEP: Service<UInt64, Clock> = Service::fixed("sim/step");

    /// `<node>/params`: a node's parameters, which answer JSON requests (`"list"`,
    /// `{"get": NAME}`, `{"set": {"name": NAME, "value": VALUE}}`) with JSON.
    pub fn params(node: &str) -> Result<Service<serde_json::Value, serde_json::Value>, NameError> {
        Service::under(node, "params")
    }
}
