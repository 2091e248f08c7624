//! The message types. Field order is wire order (postcard): append, never reorder.
//!
//! Only serde features that postcard supports are used here: no `skip_serializing_if`,
//! no `flatten`, no untagged enums. `#[serde(default)]` fields may be left out of JSON.

use serde::{Deserialize, Serialize};

macro_rules! message {
    ($($t:ident),* $(,)?) => {
        $(impl crate::Message for $t { const TYPE: &'static str = stringify!($t); })*
        /// The name of every message type, as used for the schema and `--type`.
        pub const MESSAGE_TYPES: &[&str] = &["Float64", "Bool", $(stringify!($t)),*];
    };
}

/// `std_msgs/Float64`: one number; the command of a position, velocity or effort controller.
///
/// As JSON it is `{"data": 0.5}` or the bare number `0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Float64 {
    /// The value, in the unit of what it commands (rad, rad/s, m, N·m or N).
    pub data: f64,
}

/// `std_msgs/Bool`: a switch (pause the simulator, the emergency stop).
///
/// As JSON it is `{"data": true}` or the bare `true`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Bool {
    /// The value.
    pub data: bool,
}

/// `std_msgs/UInt64`: a count (of simulator steps, say).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct UInt64 {
    /// The value.
    pub data: u64,
}

/// `sensor_msgs/JointState`: the state of a set of joints, in matching order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointState {
    /// s, simulated time of the measurement.
    #[serde(default)]
    pub stamp: f64,
    /// Joint names, as in the URDF.
    pub name: Vec<String>,
    /// rad (revolute, continuous) or m (prismatic), child relative to parent.
    #[serde(default)]
    pub position: Vec<f64>,
    /// rad/s or m/s. Empty when not measured.
    #[serde(default)]
    pub velocity: Vec<f64>,
    /// N·m or N, the effort applied. Empty when not measured.
    #[serde(default)]
    pub effort: Vec<f64>,
}

/// Efforts to apply to joints (controllers → simulator): the effort interface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointEfforts {
    /// s, simulated time of the state these efforts answer.
    #[serde(default)]
    pub stamp: f64,
    /// Physics step these efforts answer (lockstep counts on it); 0 when free-running.
    #[serde(default)]
    pub step: u64,
    /// Joint names, as in the URDF.
    pub name: Vec<String>,
    /// N·m (revolute) or N (prismatic), along the joint axis.
    pub effort: Vec<f64>,
}

/// Positions to hold joints at (controllers → simulator): the position interface, what
/// `position_controllers/*` write. The simulator's drive servo holds each named joint there
/// (within the URDF effort limit) and ignores its effort until the next reset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointPositions {
    /// s, simulated time of the state these positions answer.
    #[serde(default)]
    pub stamp: f64,
    /// Physics step these positions answer; 0 when free-running.
    #[serde(default)]
    pub step: u64,
    /// Joint names, as in the URDF.
    pub name: Vec<String>,
    /// rad (revolute) or m (prismatic).
    pub position: Vec<f64>,
}

/// `control_msgs/JointControllerState`: what a PID joint controller is doing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointControllerState {
    /// s, simulated time.
    pub stamp: f64,
    /// The controlled joint.
    pub joint: String,
    /// Setpoint: rad, m, rad/s or m/s (by controller type).
    pub set_point: f64,
    /// Measured value, same unit as `set_point`.
    pub process_value: f64,
    /// Time derivative of `process_value`.
    pub process_value_dot: f64,
    /// `set_point − process_value` (shortest angle for continuous joints).
    pub error: f64,
    /// s, time since the previous update.
    pub time_step: f64,
    /// N·m or N, the effort commanded (after saturation).
    pub command: f64,
    /// Proportional gain.
    pub p: f64,
    /// Integral gain.
    pub i: f64,
    /// Derivative gain.
    pub d: f64,
    /// Integral clamp (N·m or N).
    pub i_clamp: f64,
    /// Whether the integral is clamped by anti-windup.
    pub antiwindup: bool,
}

/// The step response of a position controller to a new command: the course's PID lab.
///
/// Published on `P/<controller>/step_response` once the joint has settled (or after 10 s, or
/// when the next command arrives).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StepResponse {
    /// s, simulated time of the command.
    pub stamp: f64,
    /// The controller.
    pub controller: String,
    /// The joint.
    pub joint: String,
    /// rad or m, where the joint was at the command.
    pub from: f64,
    /// rad or m, the command.
    pub to: f64,
    /// s, from 10 % to 90 % of the step (NaN if never reached).
    pub rise_time: f64,
    /// %, the largest excursion past the command, of the step size.
    pub overshoot: f64,
    /// s, from the command until the joint stays within `band` of it (NaN if never).
    pub settling_time: f64,
    /// rad or m, the settling band: 2 % of the step, at least 1 mrad.
    pub band: f64,
    /// rad or m, command minus position at the end.
    pub steady_state_error: f64,
    /// Whether the joint settled (false: timed out or replaced by a newer command).
    pub settled: bool,
}

/// `geometry_msgs/Point`: m, in the frame of its container.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Point {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// m.
    pub z: f64,
}

/// `geometry_msgs/Quaternion`: a unit quaternion, `[x, y, z, w]` order as in ROS.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quaternion {
    /// Vector part, x.
    pub x: f64,
    /// Vector part, y.
    pub y: f64,
    /// Vector part, z.
    pub z: f64,
    /// Scalar part.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

/// `geometry_msgs/Pose`: a position and an orientation, of a frame in its parent frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// m.
    pub position: Point,
    /// Rotation from the child frame to the parent frame.
    pub orientation: Quaternion,
}

#[cfg(feature = "nalgebra")]
impl From<&nalgebra::Isometry3<f64>> for Pose {
    fn from(iso: &nalgebra::Isometry3<f64>) -> Pose {
        let (t, q) = (iso.translation.vector, iso.rotation.coords);
        Pose { position: Point { x: t.x, y: t.y, z: t.z }, orientation: Quaternion { x: q.x, y: q.y, z: q.z, w: q.w } }
    }
}

/// `geometry_msgs/PoseStamped`: a pose in a named frame at a time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseStamped {
    /// s, simulated time.
    pub stamp: f64,
    /// The frame the pose is in (`world` or a link name).
    pub frame_id: String,
    /// The link this pose is of.
    pub child_frame_id: String,
    /// Pose of `child_frame_id` in `frame_id`.
    pub pose: Pose,
}

/// Every link's pose in the world frame (what `/tf` carries in ROS, flattened).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LinkPoses {
    /// s, simulated time.
    pub stamp: f64,
    /// Link names, as in the URDF.
    pub name: Vec<String>,
    /// Pose of each link's frame in the world frame.
    pub pose: Vec<Pose>,
}

/// `rosgraph_msgs/Clock`: simulated time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Clock {
    /// s, simulated time since the start (or the last reset).
    pub clock: f64,
    /// Physics steps since the start (or the last reset).
    pub step: u64,
}

/// A joint-space goal for the FK node: move these joints to these positions.
///
/// JSON: `{"position": [0.5, 0.2, -0.3]}`; `name` may be left out (then the chain's
/// joints, root to tip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointGoal {
    /// Chosen by the sender; echoed in the result.
    #[serde(default)]
    pub id: String,
    /// Joint names; empty means the chain's movable joints, root to tip.
    #[serde(default)]
    pub name: Vec<String>,
    /// rad or m, one per joint.
    pub position: Vec<f64>,
    /// s, time to take for the move (a trajectory); none means a step command.
    #[serde(default)]
    pub duration: Option<f64>,
}

/// A task-space goal for the IK node.
///
/// JSON: `{"position": [1.0, 0.5, 1.2]}`, optionally with `"orientation": [x, y, z, w]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseGoal {
    /// Chosen by the sender; echoed in the result.
    #[serde(default)]
    pub id: String,
    /// m, target position of the tip link, world frame.
    pub position: [f64; 3],
    /// Target orientation `[x, y, z, w]`, world frame; none means position only.
    #[serde(default)]
    pub orientation: Option<[f64; 4]>,
    /// Tip link; none means the robot's end effector.
    #[serde(default)]
    pub tip: Option<String>,
    /// Preferred IK branch (for example `front_up`); none means nearest to the current joints.
    #[serde(default)]
    pub branch: Option<String>,
    /// Move along a straight line in task space (IK per waypoint) instead of in joint space.
    #[serde(default)]
    pub cartesian: bool,
    /// s, time to take for the move; none means a step command.
    #[serde(default)]
    pub duration: Option<f64>,
}

/// A tip velocity held for a time: resolved-rate motion, the Jacobian assignment's node
/// (`P/velocity/goal` → `P/velocity/result`, a [`MotionResult`]).
///
/// JSON: `{"id": "line-1", "linear": [0.05, 0.0, 0.0], "duration": 1.0}`: the tip goes
/// `linear × duration` (5 cm here) along a straight line, at that speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct VelocityGoal {
    /// Chosen by the sender; echoed in the result.
    #[serde(default)]
    pub id: String,
    /// m/s, the tip's linear velocity, in the chain's root frame.
    pub linear: [f64; 3],
    /// s, how long to hold it.
    pub duration: f64,
}

/// Configurations to check against the scene: the `P/collision/check` service of the
/// kinematics node (a student's planner asks it what braco's own planner checks).
///
/// JSON: `{"configurations": [[0.5, 0.3, 0.6], [-0.5, 0.3, 0.6]], "motion": true}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CollisionCheck {
    /// rad or m, chain order: the configurations.
    pub configurations: Vec<Vec<f64>>,
    /// False: each configuration alone; true: each straight joint-space motion from one to the
    /// next, at braco's planner's resolution.
    #[serde(default)]
    pub motion: bool,
}

/// The answer of `P/collision/check`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct CollisionReport {
    /// One per configuration (or per motion, one fewer): whether it is free.
    pub free: Vec<bool>,
    /// The first contact found, in words (`link `link_02` touches obstacle `box``); empty
    /// when all are free.
    #[serde(default)]
    pub contact: String,
}

/// A joint-space trajectory to compute through via points: the trajectory assignment's
/// `P/trajectory/compute` service (`TrajectoryGoal` → a [`JointTrajectory`] sampled every `dt`).
///
/// JSON: `{"profile": "cubic", "via": [[0, 0, 0], [0.5, 0.2, -0.3]], "times": [0, 2],
/// "max_velocity": [1, 1, 1], "max_acceleration": [2, 2, 2], "dt": 0.01}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryGoal {
    /// Chosen by the sender.
    #[serde(default)]
    pub id: String,
    /// `cubic`, `quintic` (a polynomial per segment, at the given times) or `trapezoidal`
    /// (a trapezoidal velocity per segment, rest to rest, as fast as the limits allow).
    pub profile: String,
    /// rad or m: the via points, the start first and the goal last, one value per joint.
    pub via: Vec<Vec<f64>>,
    /// s: when each via point is reached (cubic and quintic; empty for trapezoidal).
    #[serde(default)]
    pub times: Vec<f64>,
    /// rad/s or m/s, per joint.
    pub max_velocity: Vec<f64>,
    /// rad/s² or m/s², per joint.
    pub max_acceleration: Vec<f64>,
    /// s, the sampling step of the answer.
    pub dt: f64,
}

/// The geometric Jacobian at joint positions, as the `P/jacobian/compute` service answers it.
///
/// Rows: the tip's linear velocity x, y, z (m/s) then its angular velocity x, y, z (rad/s),
/// in the chain's root frame, per unit velocity of each joint (a column per joint, root to
/// tip): the order of KDL and of the Robotics Toolbox.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Jacobian {
    /// The joints, root to tip: one column each.
    #[serde(default)]
    pub name: Vec<String>,
    /// rad or m, the joint positions it is taken at.
    #[serde(default)]
    pub position: Vec<f64>,
    /// The 6 × n matrix, row after row (`matrix[r * n + c]`).
    #[serde(default)]
    pub matrix: Vec<f64>,
    /// Yoshikawa's manipulability of the linear rows, `sqrt(det(Jv Jvᵀ))` (m³/rad³ for a
    /// 3-joint arm); 0 at a singularity.
    #[serde(default)]
    pub manipulability: f64,
    /// Empty, or why there is no Jacobian (not implemented yet, a wrong joint count).
    #[serde(default)]
    pub message: String,
}

/// How a motion goal ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionStatus {
    /// The arm reached the goal within tolerance.
    #[default]
    Succeeded,
    /// The goal was invalid (wrong joints, NaN, outside limits, unreachable); nothing moved.
    Rejected,
    /// The arm moved but did not settle within tolerance before the timeout.
    TimedOut,
    /// Replaced by a newer goal before it finished.
    Preempted,
    /// Stopped on the way: a joint left its path tolerance (a trajectory controller).
    Aborted,
}

/// The result of an FK or IK goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MotionResult {
    /// s, simulated time when the goal ended.
    pub stamp: f64,
    /// The goal's `id`.
    pub id: String,
    /// How it ended.
    pub status: MotionStatus,
    /// Why, in words (empty on success).
    pub message: String,
    /// Joint names, root to tip.
    pub name: Vec<String>,
    /// rad or m, the joint positions commanded.
    pub commanded: Vec<f64>,
    /// rad or m, the joint positions measured at the end.
    pub measured: Vec<f64>,
    /// Tip pose that FK predicts for `commanded`, world frame.
    pub predicted: Pose,
    /// Tip pose that FK gives for `measured`, world frame.
    pub reached: Pose,
    /// m, distance between the predicted (or target) and reached tip positions.
    pub position_error: f64,
    /// s, simulated time from the goal to settling.
    pub time_to_settle: f64,
    /// IK only: every solution found, each checked by FK (rad or m, root to tip).
    pub solutions: Vec<Vec<f64>>,
}

/// `trajectory_msgs/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointTrajectoryPoint {
    /// rad or m, one per joint.
    pub positions: Vec<f64>,
    /// rad/s or m/s; empty to let the controller choose.
    #[serde(default)]
    pub velocities: Vec<f64>,
    /// rad/s² or m/s²; empty to let the controller choose.
    #[serde(default)]
    pub accelerations: Vec<f64>,
    /// N·m or N; usually empty.
    #[serde(default)]
    pub effort: Vec<f64>,
    /// s, from the trajectory's start.
    pub time_from_start: f64,
}

/// `trajectory_msgs/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointTrajectory {
    /// s, simulated time to start at; 0 means now.
    #[serde(default)]
    pub stamp: f64,
    /// Joint names.
    pub joint_names: Vec<String>,
    /// The points, with increasing `time_from_start`.
    pub points: Vec<JointTrajectoryPoint>,
}

/// One obstacle of a planning scene: a name, a shape with its sizes, and a pose in the robot's
/// root frame (as a URDF `<geometry>` writes it).
///
/// JSON: `{"name": "box1", "shape": "box", "size": [0.2, 0.2, 0.4], "pose": {"position": {"x":
/// 0.5, "y": 0.0, "z": 0.2}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}}`. To move an
/// object give its `name` and `pose`; to remove one, its `name`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SceneObject {
    /// Unique in the scene; what a collision report names.
    pub name: String,
    /// `box`, `cylinder`, `sphere`, `capsule` or `mesh` (the floor is `half-space`).
    #[serde(default)]
    pub shape: String,
    /// m: a box's full sides x, y, z; a cylinder's or a capsule's radius and length (along z;
    /// a capsule's between its end spheres' centres); a sphere's radius; a mesh's scale x, y, z.
    #[serde(default)]
    pub size: Vec<f64>,
    /// Its frame in the robot's root frame.
    #[serde(default)]
    pub pose: Pose,
    /// A mesh's file (STL, COLLADA or OBJ) on the machine of the node that holds the scene;
    /// empty for a primitive.
    #[serde(default)]
    pub mesh: String,
}

/// The obstacles a node plans around, in the robot's root frame (`P/scene`, on every change
/// and once a second).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlanningScene {
    /// s, simulated time of the last change (0 before the first joint state).
    #[serde(default)]
    pub stamp: f64,
    /// The robot's root frame, which the poses are in.
    #[serde(default)]
    pub frame_id: String,
    /// Every obstacle, the floor (`ground`) first when it is there.
    #[serde(default)]
    pub objects: Vec<SceneObject>,
}

/// A planning request: from the current joints (or `start`) to joint positions, or to a tip
/// position (and orientation) through every IK branch that is free.
///
/// JSON: `{"position": [0.5, -1.0, 1.2, 0, 0, 0]}` or `{"target": [0.4, 0.2, 0.3]}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlanGoal {
    /// Chosen by the sender; echoed in the result.
    #[serde(default)]
    pub id: String,
    /// The goal's joint names; empty means the chain's, root to tip.
    #[serde(default)]
    pub name: Vec<String>,
    /// rad or m: a joint-space goal (empty when `target` is given).
    #[serde(default)]
    pub position: Vec<f64>,
    /// m: a tip position goal, world frame.
    #[serde(default)]
    pub target: Option<[f64; 3]>,
    /// `[x, y, z, w]`: with `target`, the tip's orientation; none means position only.
    #[serde(default)]
    pub orientation: Option<[f64; 4]>,
    /// rad or m, chain order: where to plan from; empty means the joints now.
    #[serde(default)]
    pub start: Vec<f64>,
    /// Fixes the planner's random choices: the same seed, scene and request, the same path.
    #[serde(default)]
    pub seed: u64,
    /// The search's budget in iterations; none means the planner's default.
    #[serde(default)]
    pub max_iterations: Option<u64>,
    /// s of wall-clock time after which the request ends (reported as such); none means only
    /// the budget ends it.
    #[serde(default)]
    pub time_limit: Option<f64>,
}

/// A plan, and (for `P/plan/goal`) how carrying it out ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PlanResult {
    /// s, simulated time when it ended.
    pub stamp: f64,
    /// The goal's `id`.
    pub id: String,
    /// `succeeded` (planned, and for a goal carried out); `rejected` with the reason (a start
    /// or goal in collision, naming the two bodies; no path within the budget); or how the
    /// motion ended (`timed_out`, `preempted`).
    pub status: MotionStatus,
    /// Why, in words (the planner's summary on success).
    pub message: String,
    /// Joint names, root to tip.
    pub name: Vec<String>,
    /// The waypoints, rad or m: start first, goal last; straight in joint space between them.
    pub path: Vec<Vec<f64>>,
    /// The path timed within the joints' velocity and acceleration limits.
    pub trajectory: JointTrajectory,
    /// Iterations of the search.
    pub iterations: u64,
    /// s of wall-clock time the planning took.
    pub planning_time: f64,
    /// rad or m: the joints measured at the end of the motion (empty for the `plan` service).
    pub measured: Vec<f64>,
}

/// Severity of a [`Log`] line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LogLevel {
    /// Detail for debugging.
    Debug,
    /// Normal operation.
    #[default]
    Info,
    /// Something was wrong and was dropped or corrected; the node goes on.
    Warn,
    /// Something failed.
    Error,
}

/// `rosgraph_msgs/Log`: a line from a node; bad input is reported this way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Log {
    /// s, simulated time (0 when the node does not know it).
    pub stamp: f64,
    /// Severity.
    pub level: LogLevel,
    /// The node that wrote it.
    pub node: String,
    /// The key it concerns (empty when none).
    pub key: String,
    /// What happened, and what to do.
    pub msg: String,
}

impl crate::Message for Float64 {
    const TYPE: &'static str = "Float64";
    fn from_json(value: serde_json::Value) -> Result<Self, serde_json::Error> {
        match value {
            serde_json::Value::Number(n) => Ok(Float64 { data: n.as_f64().unwrap_or(f64::NAN) }),
            other => serde_json::from_value(other),
        }
    }
}

impl crate::Message for Bool {
    const TYPE: &'static str = "Bool";
    fn from_json(value: serde_json::Value) -> Result<Self, serde_json::Error> {
        match value {
            serde_json::Value::Bool(data) => Ok(Bool { data }),
            other => serde_json::from_value(other),
        }
    }
}

message!(
    StepResponse,
    UInt64,
    JointState,
    JointEfforts,
    JointPositions,
    JointControllerState,
    Point,
    Quaternion,
    Pose,
    PoseStamped,
    LinkPoses,
    Clock,
    JointGoal,
    PoseGoal,
    MotionResult,
    JointTrajectoryPoint,
    JointTrajectory,
    Log,
    SceneObject,
    PlanningScene,
    PlanGoal,
    PlanResult,
    VelocityGoal,
    Jacobian,
    TrajectoryGoal,
    CollisionCheck,
    CollisionReport,
);
