//! The controllers of one robot, as plain Rust.

use braco_msgs::{JointControllerState, JointState, JointTrajectory, MotionResult, MotionStatus};
use braco_robot::{JointKind, Robot};
use nalgebra::Vector3;

use crate::{
    config::{ConfigError, ControllerConfig, ControllerType},
    pid::{Gains, Pid},
    step_response::StepRecorder,
    trajectory::{Trajectory, TrajectoryError, Waypoint},
};

/// An `effort_controllers/JointTrajectoryController`: one PID per joint on the error to the
/// trajectory's desired position, with the desired velocity's error as the derivative term.
#[derive(Debug, Clone)]
struct TrajectoryController {
    name: String,
    /// Indices in `joint_states` order.
    joints: Vec<usize>,
    names: Vec<String>,
    pids: Vec<Pid>,
    gravity: bool,
    /// (trajectory, goal) per joint, rad or m; 0: not checked.
    tolerances: Vec<(f64, f64)>,
    goal_time: f64,
    stopped_velocity: f64,
    active: Option<Trajectory>,
    /// The position held when no trajectory runs.
    hold: Option<Vec<f64>>,
    /// The desired state of the last update (where a new trajectory starts).
    desired: Option<(Vec<f64>, Vec<f64>)>,
    /// A trajectory received since the last update.
    pending: Option<JointTrajectory>,
    updates: u64,
    /// `position_controllers/JointTrajectoryController`: the spline's positions go to the
    /// position interface, no PID.
    position_interface: bool,
}

/// A gripper's goal under way (`GripperActionController`): the result comes when the
/// finger is within `tolerance` and stopped, or when it has stalled short of it.
#[derive(Debug, Clone, Copy)]
struct GripperGoal {
    /// m or rad.
    tolerance: f64,
    /// s stopped short of the goal before the result says so.
    stall_timeout: f64,
    /// rad/s or m/s.
    stall_velocity: f64,
    /// Simulated time since which the finger has been stopped.
    stopped_since: Option<f64>,
    /// Whether a goal is under way.
    active: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Position,
    Velocity,
    Effort,
    /// position_controllers/JointPositionController: the command goes to the joint's
    /// position interface as it is (the simulator's drive servo holds it there).
    PositionInterface,
}

impl Kind {
    fn positional(self) -> bool {
        matches!(self, Kind::Position | Kind::PositionInterface)
    }
}

#[derive(Debug, Clone)]
struct JointController {
    name: String,
    kind: Kind,
    joint: usize,
    pid: Pid,
    command: Option<f64>,
    lower: f64,
    upper: f64,
    continuous: bool,
    gravity: bool,
    updates: u64,
    step: Option<StepRecorder>,
    /// Set for a gripper controller: its goal, and a result for each command.
    gripper: Option<GripperGoal>,
}

/// A command, a trajectory or gains that the controller manager refuses; nothing changed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// No controller of that name (of that kind).
    #[error("no {kind}controller `{controller}`{}", if known.is_empty() { String::new() } else { format!("; there are: {known}") })]
    NoController {
        /// The name given.
        controller: String,
        /// `trajectory ` for a trajectory controller, else empty.
        kind: &'static str,
        /// The controllers there are, of that kind.
        known: String,
    },
    /// The emergency stop is on.
    #[error("controller `{controller}`: the emergency stop is on; {what} is refused until it is released")]
    Estop {
        /// The controller.
        controller: String,
        /// `the command 0.5`, `the trajectory`.
        what: String,
    },
    /// A command that is NaN or infinite.
    #[error("controller `{controller}`: the command {value} is not a finite number")]
    NotFinite {
        /// The controller.
        controller: String,
        /// The value given.
        value: f64,
    },
    /// A trajectory that does not fit its controller.
    #[error("controller `{controller}`: {problem}")]
    Trajectory {
        /// The controller.
        controller: String,
        /// What does not fit.
        problem: String,
    },
}

/// A hardware state that is not one position per driven joint: no effort was computed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("a joint state with {got} positions for {expected} joints ({names}): no efforts were computed; is it from another robot?")]
pub struct StateMismatch {
    /// Positions in the state.
    pub got: usize,
    /// The robot's movable joints.
    pub expected: usize,
    /// Their names, in `joint_states` order.
    pub names: String,
}

/// What one update produced, besides the efforts.
#[derive(Debug, Clone, Default)]
pub struct Output {
    /// N·m or N per joint, `joint_states` order.
    pub efforts: Vec<f64>,
    /// `joint_states` to publish now (joint_state_controller at its `publish_rate`).
    pub joint_states: Option<JointState>,
    /// `(controller, state)` to publish now (every 10 updates, as ros_controllers do).
    pub states: Vec<(String, JointControllerState)>,
    /// Step-response reports that finished now.
    pub step_responses: Vec<braco_msgs::StepResponse>,
    /// `(controller, result)` for trajectories and gripper commands that ended now.
    pub results: Vec<(String, MotionResult)>,
    /// Positions for the position interface (`position_controllers/*`), `joint_states` order
    /// indices; empty when no such controller runs.
    pub positions: Vec<(usize, f64)>,
}

/// The controllers of one robot: feed it each hardware state, get the efforts.
pub struct ControllerManager {
    robot: Robot,
    joints: Vec<String>,
    controllers: Vec<JointController>,
    state_rate: Option<f64>,
    last_state_pub: Option<f64>,
    last_stamp: Option<f64>,
    last_positions: Vec<f64>,
    last_efforts: Vec<f64>,
    pending: Vec<braco_msgs::StepResponse>,
    gravity: Vector3<f64>,
    estop: bool,
    trajectories: Vec<TrajectoryController>,
    /// Mimic joints, appended to `joint_states` as robot_state_publisher computes them:
    /// `(name, leader's index in joint_states, multiplier, offset)`.
    mimics: Vec<(String, usize, f64, f64)>,
}

impl std::fmt::Debug for ControllerManager {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerManager").finish_non_exhaustive()
    }
}

/// ros_controllers publish a controller's state every this many updates.
const STATE_EVERY: u64 = 10;

impl ControllerManager {
    /// The controllers `config` names for `robot`; a joint not in the URDF is an error naming
    /// the controller and its line.
    pub fn new(robot: &Robot, config: &ControllerConfig, gravity: Vector3<f64>) -> Result<Self, ConfigError> {
        let joints = robot.movable_joint_names();
        let mut controllers = Vec::new();
        let mut trajectories = Vec::new();
        let mut state_rate = None;
        for (name, spec) in &config.controllers {
            let kind = match &spec.kind {
                ControllerType::JointState => {
                    state_rate = spec.publish_rate;
                    continue;
                }
                ControllerType::EffortTrajectory | ControllerType::PositionTrajectory => {
                    let names = spec.joints.clone().unwrap_or_default();
                    let gains = spec.gains.clone().unwrap_or_default();
                    let constraints = spec.constraints.clone().unwrap_or_default();
                    let mut idx = Vec::new();
                    for j in &names {
                        let i = joints.iter().position(|n| n == j).ok_or_else(|| {
                            config.error(
                                name,
                                format!(
                                    "joint `{j}` is not a movable joint of robot `{}`; its joints are: {}",
                                    robot.name,
                                    joints.join(", ")
                                ),
                            )
                        })?;
                        idx.push(i);
                    }
                    trajectories.push(TrajectoryController {
                        name: name.clone(),
                        joints: idx,
                        pids: names.iter().map(|j| Pid::new(gains.get(j).copied().unwrap_or_default())).collect(),
                        tolerances: names
                            .iter()
                            .map(|j| constraints.joints.get(j).map_or((0.0, 0.0), |t| (t.trajectory, t.goal)))
                            .collect(),
                        names,
                        gravity: spec.gravity_compensation,
                        goal_time: constraints.goal_time,
                        stopped_velocity: constraints.stopped_velocity_tolerance,
                        active: None,
                        hold: None,
                        desired: None,
                        pending: None,
                        updates: 0,
                        position_interface: spec.kind.uses_position_interface(),
                    });
                    continue;
                }
                ControllerType::EffortPosition | ControllerType::EffortGripper => Kind::Position,
                ControllerType::PositionGripper | ControllerType::PositionPosition => Kind::PositionInterface,
                ControllerType::EffortVelocity => Kind::Velocity,
                // Unknown types are refused where the file is read.
                ControllerType::EffortEffort | ControllerType::Unknown(_) => Kind::Effort,
            };
            let joint_name = spec.joint.clone().unwrap_or_default();
            let joint = joints.iter().position(|j| *j == joint_name).ok_or_else(|| {
                config.error_at(
                    name,
                    "joint",
                    format!("joint `{joint_name}` is not a movable joint of robot `{}`; its joints are: {}", robot.name, joints.join(", ")),
                )
            })?;
            let urdf = robot.joint(&joint_name).map_err(|e| config.error(name, e.to_string()))?;
            controllers.push(JointController {
                name: name.clone(),
                kind,
                joint,
                pid: Pid::new(spec.pid.unwrap_or_default()),
                command: None,
                lower: urdf.limits.lower,
                upper: urdf.limits.upper,
                continuous: urdf.kind == JointKind::Continuous,
                gravity: spec.gravity_compensation,
                updates: 0,
                step: None,
                gripper: spec.kind.is_gripper().then(|| GripperGoal {
                    tolerance: spec.goal_tolerance.unwrap_or(0.01),
                    stall_timeout: spec.stall_timeout.unwrap_or(1.0),
                    stall_velocity: spec.stall_velocity_threshold.unwrap_or(0.001),
                    stopped_since: None,
                    active: false,
                }),
            });
        }
        let mimics = robot
            .mimic_joints()
            .into_iter()
            .filter_map(|j| {
                let (leader, multiplier, offset) = robot.mimic_leader(j);
                let k = joints.iter().position(|n| *n == robot.joints[leader].name)?;
                Some((robot.joints[j].name.clone(), k, multiplier, offset))
            })
            .collect();
        Ok(ControllerManager {
            robot: robot.clone(),
            joints,
            controllers,
            state_rate,
            last_state_pub: None,
            last_stamp: None,
            last_positions: vec![],
            last_efforts: vec![],
            pending: vec![],
            gravity,
            estop: false,
            trajectories,
            mimics,
        })
    }

    /// Names of the controllers that take a `command`.
    pub fn commandable(&self) -> Vec<String> {
        self.controllers.iter().map(|c| c.name.clone()).collect()
    }

    /// The gains of a controller.
    pub fn gains(&self, controller: &str) -> Option<Gains> {
        self.controllers.iter().find(|c| c.name == controller).map(|c| c.pid.gains)
    }

    /// Replaces a controller's gains (live tuning); the integral is kept.
    pub fn set_gains(&mut self, controller: &str, gains: Gains) -> Result<(), CommandError> {
        let c = self.controllers.iter_mut().find(|c| c.name == controller).ok_or_else(|| CommandError::NoController {
            controller: controller.into(),
            kind: "",
            known: String::new(),
        })?;
        c.pid.gains = gains;
        Ok(())
    }

    /// Whether a controller writes to the position interface (`position_controllers/*`).
    pub fn uses_position_interface(&self) -> bool {
        self.controllers.iter().any(|c| c.kind == Kind::PositionInterface) || self.trajectories.iter().any(|c| c.position_interface)
    }

    /// Names of the gripper controllers (a `command` each, and a `result` for it).
    pub fn grippers(&self) -> Vec<String> {
        self.controllers.iter().filter(|c| c.gripper.is_some()).map(|c| c.name.clone()).collect()
    }

    /// Names of the trajectory controllers (they take a `JointTrajectory` as `command`).
    pub fn trajectory_controllers(&self) -> Vec<String> {
        self.trajectories.iter().map(|c| c.name.clone()).collect()
    }

    /// Gives a trajectory controller a new trajectory, which starts at the next update (or at
    /// `stamp`, if later) from the state the arm is asked to be in then, and replaces the one
    /// running (its result: `preempted`). Joint names may come in any order; every joint of
    /// the controller must be there.
    pub fn set_trajectory(&mut self, controller: &str, trajectory: JointTrajectory) -> Result<(), CommandError> {
        let known = self.trajectory_controllers().join(", ");
        let estop = self.estop;
        let c = self.trajectories.iter_mut().find(|c| c.name == controller).ok_or_else(|| CommandError::NoController {
            controller: controller.into(),
            kind: "trajectory ",
            known,
        })?;
        if estop {
            return Err(CommandError::Estop { controller: controller.into(), what: "the trajectory".into() });
        }
        let bad = |problem: String| Err(CommandError::Trajectory { controller: controller.into(), problem });
        if let Some(j) = trajectory.joint_names.iter().find(|j| !c.names.contains(j)) {
            return bad(format!("joint `{j}` is not one of its joints ({})", c.names.join(", ")));
        }
        if let Some(j) = c.names.iter().find(|j| !trajectory.joint_names.contains(j)) {
            return bad(format!("joint `{j}` is missing from joint_names"));
        }
        if trajectory.points.is_empty() {
            return bad("the trajectory has no points".into());
        }
        c.pending = Some(trajectory);
        Ok(())
    }

    /// Clears every PID's integral and previous error (control_toolbox `reset()`): what the
    /// node does while its efforts reach nobody, so that the integrators do not wind up
    /// against an arm they cannot move.
    pub fn reset_pids(&mut self) {
        for c in &mut self.controllers {
            c.pid.reset();
        }
        for t in &mut self.trajectories {
            for p in &mut t.pids {
                p.reset();
            }
        }
    }

    /// The emergency stop. On: every position controller holds the position its joint has
    /// now (zero velocity, the PID keeps it there against gravity), every velocity controller
    /// commands zero velocity, every effort controller zero effort; commands are refused until
    /// it is released. Off: commands are taken again; the joints stay where they were held.
    pub fn set_estop(&mut self, on: bool) {
        if on && !self.estop {
            for c in &mut self.controllers {
                c.command = match c.kind {
                    Kind::Position | Kind::PositionInterface => self.last_positions.get(c.joint).copied(),
                    Kind::Velocity | Kind::Effort => Some(0.0),
                };
                if let Some(old) = c.step.take() {
                    self.pending.push(old.report(false));
                }
            }
            for c in &mut self.trajectories {
                c.pending = None;
                c.active = None;
                c.hold = Some(c.joints.iter().map(|&j| self.last_positions.get(j).copied().unwrap_or(0.0)).collect());
            }
        }
        self.estop = on;
    }

    /// Whether the emergency stop is on.
    pub fn estop(&self) -> bool {
        self.estop
    }

    /// Sets a controller's command (rad, m, rad/s, m/s, N·m or N by its type). A position is
    /// clamped to the URDF limits, as ros_controllers do; NaN is refused, and so is every
    /// command while the emergency stop is on.
    pub fn set_command(&mut self, controller: &str, value: f64) -> Result<f64, CommandError> {
        let known = self.commandable().join(", ");
        let estop = self.estop;
        let c = self.controllers.iter_mut().find(|c| c.name == controller).ok_or_else(|| CommandError::NoController {
            controller: controller.into(),
            kind: "",
            known,
        })?;
        if estop {
            return Err(CommandError::Estop { controller: controller.into(), what: format!("the command {value}") });
        }
        if !value.is_finite() {
            return Err(CommandError::NotFinite { controller: controller.into(), value });
        }
        let positional = c.kind.positional();
        let v = if positional && !c.continuous { value.clamp(c.lower, c.upper) } else { value };
        c.command = Some(v);
        if let Some(g) = &mut c.gripper {
            g.active = true;
            g.stopped_since = None;
        }
        if positional {
            if let Some(old) = c.step.take() {
                self.pending.push(old.report(false));
            }
            if let (Some(t), Some(q)) = (self.last_stamp, self.last_positions.get(c.joint)) {
                c.step = StepRecorder::new(&c.name, &self.joints[c.joint], t, *q, v);
            }
        }
        Ok(v)
    }

    /// One update for a hardware state (positions, velocities in `joint_states` order, stamp
    /// in simulated seconds). The time step is the change of stamp.
    pub fn update(&mut self, state: &JointState) -> Result<Output, StateMismatch> {
        let n = self.joints.len();
        if state.position.len() != n {
            return Err(StateMismatch { got: state.position.len(), expected: n, names: self.joints.join(", ") });
        }
        // The same state again (a simulator repeating itself for a late joiner): the same
        // answer, and no update of the controllers' history.
        if self.last_stamp == Some(state.stamp) && !self.last_efforts.is_empty() {
            return Ok(Output {
                efforts: self.last_efforts.clone(),
                step_responses: std::mem::take(&mut self.pending),
                ..Default::default()
            });
        }
        let dt = self.last_stamp.map_or(0.0, |t| state.stamp - t);
        self.last_stamp = Some(state.stamp);
        let mut out = Output { efforts: vec![0.0; n], step_responses: std::mem::take(&mut self.pending), ..Default::default() };
        let q = &state.position;
        let v = &state.velocity;
        let gravity = if self.controllers.iter().any(|c| c.gravity) || self.trajectories.iter().any(|c| c.gravity) {
            braco_kinematics::gravity_torques(&self.robot, q, self.gravity).unwrap_or_else(|_| vec![0.0; n])
        } else {
            vec![0.0; n]
        };
        for c in &mut self.controllers {
            let (pos, vel) = (q[c.joint], v.get(c.joint).copied().unwrap_or(0.0));
            // A position controller starts by holding where the joint is.
            let command = *c.command.get_or_insert(match c.kind {
                Kind::Position | Kind::PositionInterface => pos,
                _ => 0.0,
            });
            let (set_point, process, error, effort) = match c.kind {
                Kind::Position => {
                    let error = if c.continuous { braco_kinematics::normalize_angle(command - pos) } else { command - pos };
                    (command, pos, error, c.pid.update(error, dt))
                }
                Kind::Velocity => {
                    let error = command - vel;
                    (command, vel, error, c.pid.update(error, dt))
                }
                Kind::Effort => (command, 0.0, 0.0, command),
                Kind::PositionInterface => {
                    out.positions.push((c.joint, command));
                    (command, pos, command - pos, 0.0)
                }
            };
            let effort = effort + if c.gravity && c.kind != Kind::PositionInterface { gravity[c.joint] } else { 0.0 };
            if let Some(rec) = &mut c.step {
                if let Some(report) = rec.push(state.stamp, pos) {
                    out.step_responses.push(report);
                    c.step = None;
                }
            }
            if let Some(g) = c.gripper.as_mut().filter(|g| g.active) {
                let stopped = vel.abs() <= g.stall_velocity;
                let since = if stopped {
                    *g.stopped_since.get_or_insert(state.stamp)
                } else {
                    g.stopped_since = None;
                    state.stamp
                };
                let off = (command - pos).abs();
                let result = |status, message: String| MotionResult {
                    stamp: state.stamp,
                    status,
                    message,
                    name: vec![self.joints[c.joint].clone()],
                    commanded: vec![command],
                    measured: vec![pos],
                    ..Default::default()
                };
                if stopped && off <= g.tolerance {
                    out.results.push((c.name.clone(), result(MotionStatus::Succeeded, format!("reached {command:.4}, {off:.1e} from it"))));
                    g.active = false;
                } else if stopped && state.stamp - since >= g.stall_timeout {
                    let msg = format!(
                        "stalled at {pos:.4}, {off:.4} short of {command:.4} (something holds the fingers, or the effort is too small)"
                    );
                    out.results.push((c.name.clone(), result(MotionStatus::Aborted, msg)));
                    g.active = false;
                }
            }
            out.efforts[c.joint] += effort;
            c.updates += 1;
            if c.updates % STATE_EVERY == 0 {
                let g = c.pid.gains;
                out.states.push((
                    c.name.clone(),
                    JointControllerState {
                        stamp: state.stamp,
                        joint: self.joints[c.joint].clone(),
                        set_point,
                        process_value: process,
                        process_value_dot: vel,
                        error,
                        time_step: dt,
                        command: effort,
                        p: g.p,
                        i: g.i,
                        d: g.d,
                        i_clamp: g.clamps().1,
                        antiwindup: g.antiwindup,
                    },
                ));
            }
        }
        for c in &mut self.trajectories {
            let (efforts, result) = c.update(state, dt, &gravity);
            for (k, &j) in c.joints.iter().enumerate() {
                if c.position_interface {
                    if let Some((pos, _)) = &c.desired {
                        out.positions.push((j, pos[k]));
                    }
                } else {
                    out.efforts[j] += efforts[k];
                }
            }
            // Each joint's desired and actual position, as per-joint controllers report them.
            c.updates += 1;
            if c.updates % STATE_EVERY == 0 {
                if let Some((pos, _)) = &c.desired {
                    for (k, &j) in c.joints.iter().enumerate() {
                        let g = c.pids[k].gains;
                        let process = state.position[j];
                        out.states.push((
                            c.name.clone(),
                            JointControllerState {
                                stamp: state.stamp,
                                joint: c.names[k].clone(),
                                set_point: pos[k],
                                process_value: process,
                                process_value_dot: state.velocity.get(j).copied().unwrap_or(0.0),
                                error: pos[k] - process,
                                time_step: dt,
                                command: efforts[k],
                                p: g.p,
                                i: g.i,
                                d: g.d,
                                i_clamp: g.clamps().1,
                                antiwindup: g.antiwindup,
                            },
                        ));
                    }
                }
            }
            if let Some(r) = result {
                out.results.push((c.name.clone(), r));
            }
        }
        self.last_positions.clone_from(q);
        self.last_efforts.clone_from(&out.efforts);
        if let Some(rate) = self.state_rate {
            let due = self.last_state_pub.is_none_or(|t| state.stamp - t >= 1.0 / rate - 1e-9);
            if due {
                self.last_state_pub = Some(state.stamp);
                let mut js = state.clone();
                // After the driven joints, so that their indices stay those of every joint
                // vector braco exchanges.
                for (name, k, multiplier, offset) in &self.mimics {
                    js.name.push(name.clone());
                    js.position.push(multiplier * state.position[*k] + offset);
                    if js.velocity.len() > *k {
                        js.velocity.push(multiplier * state.velocity[*k]);
                    }
                    if js.effort.len() > *k {
                        js.effort.push(0.0);
                    }
                }
                out.joint_states = Some(js);
            }
        }
        Ok(out)
    }
}

impl TrajectoryController {
    fn result(&self, state: &JointState, status: MotionStatus, message: String) -> MotionResult {
        MotionResult {
            stamp: state.stamp,
            status,
            message,
            name: self.names.clone(),
            commanded: self.active.as_ref().map(|t| t.goal().to_vec()).unwrap_or_default(),
            measured: self.joints.iter().map(|&j| state.position[j]).collect(),
            ..Default::default()
        }
    }

    /// One update: the efforts for this controller's joints, and a result if the
    /// trajectory ended.
    fn update(&mut self, state: &JointState, dt: f64, gravity: &[f64]) -> (Vec<f64>, Option<MotionResult>) {
        let t = state.stamp;
        let q: Vec<f64> = self.joints.iter().map(|&j| state.position[j]).collect();
        let v: Vec<f64> = self.joints.iter().map(|&j| state.velocity.get(j).copied().unwrap_or(0.0)).collect();
        let mut result = None;
        if let Some(msg) = self.pending.take() {
            let (p0, v0) = self.desired.clone().unwrap_or_else(|| (q.clone(), vec![0.0; q.len()]));
            let start_time = if msg.stamp > t { msg.stamp } else { t };
            let order: Vec<usize> = self.names.iter().map(|n| msg.joint_names.iter().position(|m| m == n).unwrap_or(0)).collect();
            let pick =
                |v: &[f64]| -> Option<Vec<f64>> { (v.len() == msg.joint_names.len()).then(|| order.iter().map(|&i| v[i]).collect()) };
            let points: Result<Vec<Waypoint>, TrajectoryError> = msg
                .points
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let position = pick(&p.positions).ok_or_else(|| {
                        TrajectoryError(format!("point {i} has {} positions for {} joints", p.positions.len(), msg.joint_names.len()))
                    })?;
                    Ok(Waypoint {
                        time: start_time + p.time_from_start,
                        position,
                        velocity: pick(&p.velocities),
                        acceleration: pick(&p.accelerations),
                    })
                })
                .collect();
            let start = Waypoint { time: start_time, position: p0, velocity: Some(v0), acceleration: None };
            match points.and_then(|pts| Trajectory::new(start, pts)) {
                Ok(traj) => {
                    if self.active.is_some() {
                        result = Some(self.result(state, MotionStatus::Preempted, "replaced by a newer trajectory".into()));
                    }
                    self.active = Some(traj);
                    self.hold = None;
                }
                Err(e) => result = Some(self.result(state, MotionStatus::Rejected, e.to_string())),
            }
        }
        let (pos, vel) = match &self.active {
            Some(traj) => {
                let s = traj.sample(t);
                (s.position, s.velocity)
            }
            None => (self.hold.get_or_insert_with(|| q.clone()).clone(), vec![0.0; q.len()]),
        };
        let mut efforts = Vec::with_capacity(q.len());
        for k in 0..q.len() {
            let e = self.pids[k].update_with_rate(pos[k] - q[k], vel[k] - v[k], dt);
            efforts.push(e + if self.gravity { gravity[self.joints[k]] } else { 0.0 });
        }
        if let Some(traj) = &self.active {
            let end = traj.end_time();
            let errors: Vec<f64> = (0..q.len()).map(|k| (pos[k] - q[k]).abs()).collect();
            if t < end {
                if let Some(k) = (0..q.len()).find(|&k| self.tolerances[k].0 > 0.0 && errors[k] > self.tolerances[k].0) {
                    let msg = format!(
                        "joint `{}` is {:.4} from its path, beyond its trajectory tolerance {}; holding where it is",
                        self.names[k], errors[k], self.tolerances[k].0
                    );
                    result = Some(self.result(state, MotionStatus::Aborted, msg));
                    self.hold = Some(q.clone());
                    self.active = None;
                }
            } else {
                let goal = traj.goal();
                let within = (0..q.len()).all(|k| self.tolerances[k].1 == 0.0 || (goal[k] - q[k]).abs() <= self.tolerances[k].1);
                let stopped = v.iter().all(|x| x.abs() <= self.stopped_velocity);
                if within && stopped {
                    result = Some(self.result(
                        state,
                        MotionStatus::Succeeded,
                        format!("reached within tolerance {:.3} s after the last point's time", t - end),
                    ));
                    self.hold = Some(goal.to_vec());
                    self.active = None;
                } else if self.goal_time > 0.0 && t > end + self.goal_time {
                    let worst = (0..q.len()).max_by(|&a, &b| (goal[a] - q[a]).abs().total_cmp(&(goal[b] - q[b]).abs())).unwrap_or(0);
                    let msg = format!(
                        "not at the goal {} s after the last point's time (goal_time): joint `{}` is {:.4} away",
                        self.goal_time,
                        self.names[worst],
                        (goal[worst] - q[worst]).abs()
                    );
                    result = Some(self.result(state, MotionStatus::TimedOut, msg));
                    self.hold = Some(goal.to_vec());
                    self.active = None;
                }
            }
        }
        self.desired = Some(match &self.active {
            Some(_) => (pos, vel),
            None => (self.hold.clone().unwrap_or(q), vec![0.0; self.joints.len()]),
        });
        (efforts, result)
    }
}
