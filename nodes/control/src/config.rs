//! The ROS controller YAML, as the paper (and every ros_control tutorial) writes it:
//! the top key is the namespace; under it, one entry per controller with its `type`,
//! `joint` and `publish_rate` or `pid: {p, i, d, i_clamp, …}`.
//!
//! braco adds one optional key per effort controller, `gravity_compensation: true`, which
//! adds the static gravity load of the current pose to the PID's effort.
//!
//! The ROS 2 form (`controller_manager: ros__parameters: {update_rate, <name>: {type}}`, and
//! each controller's `<name>: ros__parameters: {joints, ...}`) is read too, and becomes the
//! same controllers ([`ControllerConfig::from_str`] says which type becomes which).

use std::{collections::BTreeMap, path::Path};

use serde::Deserialize;

use crate::pid::Gains;

/// A controller's `type`, parsed once where the YAML is read: the ros_control types braco
/// runs, by their ROS names (`effort_controllers/JointPositionController`), and any other
/// name kept as [`ControllerType::Unknown`] so that the file's check can name it with its
/// line.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(from = "String")]
pub enum ControllerType {
    /// `joint_state_controller/JointStateController`: publishes `joint_states`.
    JointState,
    /// `effort_controllers/JointPositionController`: a PID on the position error, out as effort.
    EffortPosition,
    /// `effort_controllers/JointVelocityController`: a PID on the velocity error, out as effort.
    EffortVelocity,
    /// `effort_controllers/JointEffortController`: the command is the effort.
    EffortEffort,
    /// `effort_controllers/JointTrajectoryController`: splines, a PID per joint on effort.
    EffortTrajectory,
    /// `position_controllers/JointPositionController`: the simulator's position interface.
    PositionPosition,
    /// `position_controllers/JointTrajectoryController`: splines to the position interface.
    PositionTrajectory,
    /// `position_controllers/GripperActionController`: a finger on the position interface.
    PositionGripper,
    /// `effort_controllers/GripperActionController`: a finger under a PID on effort.
    EffortGripper,
    /// Any other name, as written.
    Unknown(String),
}

impl ControllerType {
    /// Every type braco runs.
    pub const ALL: [ControllerType; 9] = [
        ControllerType::JointState,
        ControllerType::EffortPosition,
        ControllerType::EffortVelocity,
        ControllerType::EffortEffort,
        ControllerType::EffortTrajectory,
        ControllerType::PositionPosition,
        ControllerType::PositionTrajectory,
        ControllerType::PositionGripper,
        ControllerType::EffortGripper,
    ];

    /// The ROS name, `package/Type`.
    pub fn as_str(&self) -> &str {
        match self {
            ControllerType::JointState => "joint_state_controller/JointStateController",
            ControllerType::EffortPosition => "effort_controllers/JointPositionController",
            ControllerType::EffortVelocity => "effort_controllers/JointVelocityController",
            ControllerType::EffortEffort => "effort_controllers/JointEffortController",
            ControllerType::EffortTrajectory => "effort_controllers/JointTrajectoryController",
            ControllerType::PositionPosition => "position_controllers/JointPositionController",
            ControllerType::PositionTrajectory => "position_controllers/JointTrajectoryController",
            ControllerType::PositionGripper => "position_controllers/GripperActionController",
            ControllerType::EffortGripper => "effort_controllers/GripperActionController",
            ControllerType::Unknown(name) => name,
        }
    }

    /// A `JointPositionController` of either interface: one joint, a `Float64` position.
    pub fn is_joint_position(&self) -> bool {
        matches!(self, ControllerType::EffortPosition | ControllerType::PositionPosition)
    }

    /// A `JointTrajectoryController` of either interface.
    pub fn is_trajectory(&self) -> bool {
        matches!(self, ControllerType::EffortTrajectory | ControllerType::PositionTrajectory)
    }

    /// A `GripperActionController` of either interface.
    pub fn is_gripper(&self) -> bool {
        matches!(self, ControllerType::PositionGripper | ControllerType::EffortGripper)
    }

    /// Drives the simulator's position interface (`hardware/position`), not efforts.
    pub fn uses_position_interface(&self) -> bool {
        matches!(self, ControllerType::PositionPosition | ControllerType::PositionTrajectory | ControllerType::PositionGripper)
    }

    /// Needs `pid` gains in its entry.
    fn needs_pid(&self) -> bool {
        matches!(self, ControllerType::EffortPosition | ControllerType::EffortVelocity | ControllerType::EffortGripper)
    }

    /// The names of every type braco runs, for an error message.
    fn names() -> String {
        ControllerType::ALL.iter().map(ControllerType::as_str).collect::<Vec<_>>().join(", ")
    }
}

impl From<String> for ControllerType {
    fn from(name: String) -> Self {
        ControllerType::ALL.into_iter().find(|t| t.as_str() == name).unwrap_or(ControllerType::Unknown(name))
    }
}

impl From<&str> for ControllerType {
    fn from(name: &str) -> Self {
        ControllerType::from(name.to_string())
    }
}

impl PartialEq<&str> for ControllerType {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl std::fmt::Display for ControllerType {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The tolerances of a trajectory controller (ros_controllers' `constraints`); 0 means "not
/// checked", as there.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
pub struct Constraints {
    /// s after the last point's time by which the goal must be met (0: no limit).
    #[serde(default)]
    pub goal_time: f64,
    /// rad/s or m/s: a joint slower than this has stopped.
    #[serde(default = "default_stopped_velocity")]
    pub stopped_velocity_tolerance: f64,
    /// Per joint: `{trajectory: rad, goal: rad}`.
    #[serde(flatten)]
    pub joints: BTreeMap<String, JointTolerance>,
}

fn default_stopped_velocity() -> f64 {
    0.01
}

/// One joint's tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct JointTolerance {
    /// rad or m: the largest error on the way; beyond it the trajectory is aborted.
    #[serde(default)]
    pub trajectory: f64,
    /// rad or m: the largest error at the end.
    #[serde(default)]
    pub goal: f64,
}

/// One controller's entry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// `package/Type`, e.g. `effort_controllers/JointPositionController`.
    #[serde(rename = "type")]
    pub kind: ControllerType,
    /// The joint it drives.
    #[serde(default)]
    pub joint: Option<String>,
    /// Hz (joint_state_controller).
    #[serde(default)]
    pub publish_rate: Option<f64>,
    /// The PID gains (effort position and velocity controllers).
    #[serde(default)]
    pub pid: Option<Gains>,
    /// braco: add the static gravity load to the effort.
    #[serde(default)]
    pub gravity_compensation: bool,
    /// The joints of a trajectory controller, in its order.
    #[serde(default)]
    pub joints: Option<Vec<String>>,
    /// A trajectory controller's PID gains per joint.
    #[serde(default)]
    pub gains: Option<BTreeMap<String, Gains>>,
    /// A trajectory controller's tolerances.
    #[serde(default)]
    pub constraints: Option<Constraints>,
    /// Hz; accepted as ros_controllers do (braco publishes results, not a state stream).
    #[serde(default)]
    pub state_publish_rate: Option<f64>,
    /// Hz; accepted as ros_controllers do.
    #[serde(default)]
    pub action_monitor_rate: Option<f64>,
    /// s; accepted as ros_controllers do.
    #[serde(default)]
    pub stop_trajectory_duration: Option<f64>,
    /// A gripper's goal tolerance, m or rad (`GripperActionController`; default 0.01).
    #[serde(default)]
    pub goal_tolerance: Option<f64>,
    /// A gripper's largest effort, N or N·m (`GripperActionController`; 0 or none: the URDF's).
    #[serde(default)]
    pub max_effort: Option<f64>,
    /// s a gripper may be stopped short of its goal before it reports (`GripperActionController`; default 1).
    #[serde(default)]
    pub stall_timeout: Option<f64>,
    /// rad/s or m/s below which a gripper counts as stopped (`GripperActionController`; default 0.001).
    #[serde(default)]
    pub stall_velocity_threshold: Option<f64>,
}

impl ControllerSpec {
    /// A spec of `kind` with nothing else set.
    fn of(kind: ControllerType) -> ControllerSpec {
        ControllerSpec {
            kind,
            joint: None,
            publish_rate: None,
            pid: None,
            gravity_compensation: false,
            joints: None,
            gains: None,
            constraints: None,
            state_publish_rate: None,
            action_monitor_rate: None,
            stop_trajectory_duration: None,
            goal_tolerance: None,
            max_effort: None,
            stall_timeout: None,
            stall_velocity_threshold: None,
        }
    }
}

/// A controller YAML file: a namespace and its controllers.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerConfig {
    /// The top key (`arm_model`).
    pub namespace: String,
    /// Controllers by name.
    pub controllers: BTreeMap<String, ControllerSpec>,
    /// The text, for line numbers in later errors.
    text: String,
    /// Where it came from.
    pub source: String,
}

/// A controller file that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// Not valid YAML, or a key that is not known (serde names it, with the line).
    #[error("{file}: {message}")]
    Yaml {
        /// The file.
        file: String,
        /// serde's message, with line and column.
        message: String,
    },
    /// Not one namespace at the top.
    #[error("{file}: the top level must be one namespace (like `arm_model:`), found {found}")]
    Namespace {
        /// The file.
        file: String,
        /// What was there.
        found: String,
    },
    /// Something wrong with one controller.
    #[error("{file}:{line}: controller `{controller}`: {problem}")]
    Controller {
        /// The file.
        file: String,
        /// The line of the controller's key.
        line: usize,
        /// The controller.
        controller: String,
        /// What is wrong and what to do.
        problem: String,
    },
}

impl ControllerConfig {
    /// Reads a controller YAML file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::Yaml { file: path.display().to_string(), message: format!("cannot read: {e}") })?;
        Self::from_str(&text, &path.display().to_string())
    }

    /// Parses controller YAML text, ROS 1 or ROS 2 form; `source` names it in errors.
    ///
    /// The ROS 2 types become braco's:
    /// - `joint_state_broadcaster/JointStateBroadcaster`: `joint_state_controller`, at the
    ///   broadcaster's `update_rate`, else the controller manager's, else 50 Hz;
    /// - `joint_trajectory_controller/JointTrajectoryController`: with an `effort` command
    ///   interface, `effort_controllers/JointTrajectoryController` (its `gains`); otherwise
    ///   `position_controllers/JointTrajectoryController`;
    /// - `forward_command_controller/ForwardCommandController` (`interface_name`) and the
    ///   `*_controllers/JointGroup*Controller`s: one controller per joint (position or effort
    ///   interface), named `<controller>/<joint>` when there are several joints;
    /// - `position_controllers/GripperActionController` and
    ///   `parallel_gripper_action_controller/GripperActionController`: the gripper controller.
    pub fn from_str(text: &str, source: &str) -> Result<Self, ConfigError> {
        let yaml_err = |e: serde_yaml_ng::Error| ConfigError::Yaml { file: source.into(), message: e.to_string() };
        let value: serde_yaml_ng::Value = serde_yaml_ng::from_str(text).map_err(yaml_err)?;
        let is_ros2 = value.as_mapping().is_some_and(|m| m.values().any(|v| v.get("ros__parameters").is_some()));
        let (namespace, controllers) = if is_ros2 {
            (String::new(), ros2_controllers(&value, text, source)?)
        } else {
            let top: BTreeMap<String, BTreeMap<String, ControllerSpec>> = serde_yaml_ng::from_str(text).map_err(yaml_err)?;
            if top.len() != 1 {
                return Err(ConfigError::Namespace {
                    file: source.into(),
                    found: format!("{} keys ({})", top.len(), top.keys().cloned().collect::<Vec<_>>().join(", ")),
                });
            }
            top.into_iter().next().unwrap_or_default()
        };
        let config = ControllerConfig { namespace, controllers, text: text.to_string(), source: source.into() };
        for (name, spec) in &config.controllers {
            let bad = |problem: String| config.error(name, problem);
            if let ControllerType::Unknown(name) = &spec.kind {
                return Err(bad(format!("unknown type `{name}`; braco runs: {}", ControllerType::names())));
            }
            if spec.kind == ControllerType::JointState {
                match spec.publish_rate {
                    None => return Err(bad("no `publish_rate`: add `publish_rate: 50` (Hz)".into())),
                    Some(r) if !(r > 0.0 && r.is_finite()) => return Err(bad(format!("publish_rate {r} must be a positive number of Hz"))),
                    _ => {}
                }
            } else if spec.kind.is_trajectory() {
                let Some(joints) = spec.joints.as_ref().filter(|j| !j.is_empty()) else {
                    return Err(bad("no `joints`: list the URDF joints it drives, e.g. `joints: [base_to_00, 00_to_01, 01_to_02]`".into()));
                };
                let gains = spec.gains.clone().unwrap_or_default();
                if spec.kind.uses_position_interface() {
                    if let Some(j) = gains.keys().find(|g| !joints.contains(g)) {
                        return Err(bad(format!("gains for `{j}`, which is not in `joints`")));
                    }
                    continue;
                }
                if let Some(j) = joints.iter().find(|j| !gains.contains_key(*j)) {
                    return Err(bad(format!("no gains for joint `{j}`: add `gains: {{{j}: {{p: 100.0, i: 0.01, d: 10.0}}}}`")));
                }
                if let Some(j) = gains.keys().find(|g| !joints.contains(g)) {
                    return Err(bad(format!("gains for `{j}`, which is not in `joints`")));
                }
                if let Some(c) = &spec.constraints {
                    if let Some(j) = c.joints.keys().find(|g| !joints.contains(g)) {
                        return Err(bad(format!("constraints for `{j}`, which is not in `joints`")));
                    }
                }
            } else {
                if spec.joint.is_none() {
                    return Err(bad("no `joint`: name the URDF joint it drives".into()));
                }
                if spec.kind.needs_pid() && spec.pid.is_none() {
                    return Err(bad("no `pid`: add `pid: {p: 100.0, i: 0.01, d: 10.0}`".into()));
                }
            }
        }
        Ok(config)
    }

    /// The controllers a robot gets when it has no controller file: `joint_state_controller`
    /// at 50 Hz, and for each movable joint `<joint>_position_controller`, a
    /// `position_controllers/JointPositionController`. The simulator's position interface,
    /// not a PID on effort: its drive servo holds the joint with the URDF's full effort at
    /// 1 mrad of error, so an arm moves from its sliders, `fk/goal`, `ik/goal` and
    /// trajectories with no gain to tune, which a description without a controller file has
    /// none of (and a PID tuned for no arm in particular would make some arms oscillate).
    pub fn defaults(robot: &braco_robot::Robot) -> ControllerConfig {
        let mut controllers = BTreeMap::new();
        let mut states = ControllerSpec::of(ControllerType::JointState);
        states.publish_rate = Some(50.0);
        controllers.insert("joint_state_controller".to_string(), states);
        for joint in robot.movable_joint_names() {
            let mut spec = ControllerSpec::of(ControllerType::PositionPosition);
            spec.joint = Some(joint.clone());
            controllers.insert(format!("{joint}_position_controller"), spec);
        }
        let source = format!("braco's defaults for `{}` (no controller file)", robot.name);
        ControllerConfig { namespace: String::new(), controllers, text: String::new(), source }
    }

    /// The `JointPositionController` (either interface) that drives `joint`: the one a
    /// motion goal or a slider commands.
    pub fn position_controller_of(&self, joint: &str) -> Option<&str> {
        self.controllers.iter().find(|(_, c)| c.kind.is_joint_position() && c.joint.as_deref() == Some(joint)).map(|(n, _)| n.as_str())
    }

    /// Every `JointPositionController` (either interface), with the joint it drives.
    pub fn position_controllers(&self) -> impl Iterator<Item = (&str, &ControllerSpec)> {
        self.controllers.iter().filter(|(_, c)| c.kind.is_joint_position()).map(|(n, c)| (n.as_str(), c))
    }

    /// Every trajectory controller with its joints, in its order.
    pub fn trajectory_controllers(&self) -> impl Iterator<Item = (&str, &[String])> {
        self.controllers.iter().filter(|(_, c)| c.kind.is_trajectory()).filter_map(|(n, c)| Some((n.as_str(), c.joints.as_deref()?)))
    }

    /// Every gripper controller with its finger joint.
    pub fn gripper_controllers(&self) -> impl Iterator<Item = (&str, &str)> {
        self.controllers.iter().filter(|(_, c)| c.kind.is_gripper()).filter_map(|(n, c)| Some((n.as_str(), c.joint.as_deref()?)))
    }

    /// An error about one controller, with the line where it is written.
    pub fn error(&self, controller: &str, problem: String) -> ConfigError {
        let line = self.controller_line(controller).map_or(0, |i| i + 1);
        ConfigError::Controller { file: self.source.clone(), line, controller: controller.into(), problem }
    }

    /// Like [`ControllerConfig::error`], at the line of the controller's `field` (`joint`):
    /// the line a student has to fix. The controller's own line when the field is not on a
    /// line of its own (flow style, `{joint: j}`).
    pub fn error_at(&self, controller: &str, field: &str, problem: String) -> ConfigError {
        let lines: Vec<&str> = self.text.lines().collect();
        let indent = |l: &str| l.len() - l.trim_start().len();
        let key = format!("{field}:");
        let line = self.controller_line(controller).map_or(0, |start| {
            let mut block = lines[start + 1..].iter().take_while(|l| l.trim().is_empty() || indent(l) > indent(lines[start]));
            block.position(|l| l.trim_start().starts_with(&key)).map_or(start + 1, |k| start + 2 + k)
        });
        ConfigError::Controller { file: self.source.clone(), line, controller: controller.into(), problem }
    }

    /// The index of the line that opens `controller`'s block.
    fn controller_line(&self, controller: &str) -> Option<usize> {
        let key = format!("{controller}:");
        self.text.lines().position(|l| l.trim_start().starts_with(&key))
    }
}

/// The controllers of a ROS 2 controller file, as braco's specs (see
/// [`ControllerConfig::from_str`] for the mapping).
fn ros2_controllers(value: &serde_yaml_ng::Value, text: &str, source: &str) -> Result<BTreeMap<String, ControllerSpec>, ConfigError> {
    use serde_yaml_ng::Value;
    let line_of = |key: &str| text.lines().position(|l| l.trim_start().starts_with(&format!("{key}:"))).map_or(0, |i| i + 1);
    let bad = |controller: &str, problem: String| ConfigError::Controller {
        file: source.into(),
        line: line_of(controller),
        controller: controller.into(),
        problem,
    };
    let top = value.as_mapping().cloned().unwrap_or_default();
    // Keys as ROS 2 writes them: `name`, `/name`, `ns/name` or `/**/name`.
    let short = |k: &Value| k.as_str().map(|s| s.rsplit('/').next().unwrap_or(s).to_string());
    let params =
        |name: &str| top.iter().find(|(k, _)| short(k).as_deref() == Some(name)).and_then(|(_, v)| v.get("ros__parameters")).cloned();
    let manager = params("controller_manager").ok_or_else(|| ConfigError::Namespace {
        file: source.into(),
        found: "a ROS 2 file without `controller_manager: ros__parameters:` (it lists the controllers and their types)".into(),
    })?;
    let update_rate = manager.get("update_rate").and_then(Value::as_f64);
    let strings = |v: Option<&Value>| -> Vec<String> {
        v.and_then(Value::as_sequence).map(|s| s.iter().filter_map(|x| x.as_str().map(str::to_string)).collect()).unwrap_or_default()
    };
    let mut out = BTreeMap::new();
    for (key, entry) in manager.as_mapping().into_iter().flatten() {
        let (Some(name), Some(kind)) = (key.as_str(), entry.get("type").and_then(Value::as_str)) else { continue };
        let own = params(name).unwrap_or(Value::Null);
        let joints = strings(own.get("joints"));
        let joint = own.get("joint").and_then(Value::as_str).map(str::to_string).or_else(|| (joints.len() == 1).then(|| joints[0].clone()));
        let gains: Option<BTreeMap<String, Gains>> =
            own.get("gains").map(|g| serde_yaml_ng::from_value(g.clone())).transpose().map_err(|e| bad(name, format!("gains: {e}")))?;
        let command_interfaces = strings(own.get("command_interfaces"));
        let mut spec = ControllerSpec::of(ControllerType::Unknown(String::new()));
        match kind {
            "joint_state_broadcaster/JointStateBroadcaster" => {
                spec.kind = ControllerType::JointState;
                spec.publish_rate = Some(own.get("update_rate").and_then(Value::as_f64).or(update_rate).unwrap_or(50.0));
            }
            "joint_trajectory_controller/JointTrajectoryController" => {
                let effort = command_interfaces.iter().any(|i| i == "effort");
                spec.kind = if effort { ControllerType::EffortTrajectory } else { ControllerType::PositionTrajectory };
                spec.joints = Some(joints.clone());
                spec.gains = gains;
                let c = own.get("constraints");
                spec.constraints = Some(Constraints {
                    goal_time: c.and_then(|c| c.get("goal_time")).and_then(Value::as_f64).unwrap_or(0.0),
                    stopped_velocity_tolerance: c.and_then(|c| c.get("stopped_velocity_tolerance")).and_then(Value::as_f64).unwrap_or_else(default_stopped_velocity),
                    joints: joints
                        .iter()
                        .filter_map(|j| {
                            let t = c?.get(j.as_str())?;
                            let f = |k: &str| t.get(k).and_then(Value::as_f64).unwrap_or(0.0);
                            Some((j.clone(), JointTolerance { trajectory: f("trajectory"), goal: f("goal") }))
                        })
                        .collect(),
                });
            }
            "forward_command_controller/ForwardCommandController"
            | "position_controllers/JointGroupPositionController"
            | "effort_controllers/JointGroupEffortController"
            | "velocity_controllers/JointGroupVelocityController" => {
                let interface = own.get("interface_name").and_then(Value::as_str).map(str::to_string).unwrap_or_else(|| kind.split('_').next().unwrap_or("").to_string());
                let per_joint = match interface.as_str() {
                    "position" => ControllerType::PositionPosition,
                    "effort" => ControllerType::EffortEffort,
                    other => {
                        return Err(bad(
                            name,
                            format!("`{kind}` on the `{other}` interface: braco's simulator has position and effort interfaces; use `interface_name: position` or `effort`, or effort_controllers/JointVelocityController with a pid"),
                        ))
                    }
                };
                if joints.is_empty() {
                    return Err(bad(name, "no `joints`: list the URDF joints it drives".into()));
                }
                for j in &joints {
                    let mut one = ControllerSpec::of(per_joint.clone());
                    one.joint = Some(j.clone());
                    out.insert(if joints.len() == 1 { name.to_string() } else { format!("{name}/{j}") }, one);
                }
                continue;
            }
            "position_controllers/GripperActionController" | "parallel_gripper_action_controller/GripperActionController" | "effort_controllers/GripperActionController" => {
                spec.kind = if kind.starts_with("effort") { ControllerType::EffortGripper } else { ControllerType::PositionGripper };
                spec.joint = joint;
                spec.pid = own.get("gains").and_then(|g| g.get(spec.joint.as_deref().unwrap_or(""))).and_then(|g| serde_yaml_ng::from_value(g.clone()).ok());
                spec.goal_tolerance = own.get("goal_tolerance").and_then(Value::as_f64);
                spec.max_effort = own.get("max_effort").and_then(Value::as_f64);
                spec.stall_timeout = own.get("stall_timeout").and_then(Value::as_f64);
                spec.stall_velocity_threshold = own.get("stall_velocity_threshold").and_then(Value::as_f64);
            }
            other if other.starts_with("effort_controllers/") || other.starts_with("position_controllers/") => {
                // The ROS 1 names under ROS 2 parameters: taken as they are.
                let parsed: Result<ControllerSpec, _> = serde_yaml_ng::from_value({
                    let mut m = own.as_mapping().cloned().unwrap_or_default();
                    m.insert("type".into(), other.into());
                    Value::Mapping(m)
                });
                spec = parsed.map_err(|e| bad(name, e.to_string()))?;
            }
            other => {
                return Err(bad(
                    name,
                    format!(
                        "unknown type `{other}`; braco runs, from ROS 2: joint_state_broadcaster/JointStateBroadcaster, joint_trajectory_controller/JointTrajectoryController, forward_command_controller/ForwardCommandController, position_controllers/JointGroupPositionController, effort_controllers/JointGroupEffortController, position_controllers/GripperActionController; and {}",
                        ControllerType::names()
                    ),
                ))
            }
        }
        out.insert(name.to_string(), spec);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = include_str!("../../../config/arm_model_control.yaml");

    #[test]
    fn the_papers_yaml_loads_unchanged() {
        let c = ControllerConfig::from_str(PAPER, "arm_model_control.yaml").unwrap();
        assert_eq!(c.namespace, "arm_model");
        assert_eq!(c.controllers.len(), 4);
        assert_eq!(c.controllers["joint_state_controller"].publish_rate, Some(50.0));
        let j2 = &c.controllers["joint2_position_controller"];
        assert_eq!(j2.joint.as_deref(), Some("00_to_01"));
        let pid = j2.pid.unwrap();
        assert_eq!((pid.p, pid.i, pid.d, pid.clamps()), (100.0, 0.01, 10.0, (0.0, 0.0)));
    }

    const ROS2: &str = "controller_manager:
  ros__parameters:
    update_rate: 500
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
    arm_controller:
      type: joint_trajectory_controller/JointTrajectoryController
    effort_arm:
      type: joint_trajectory_controller/JointTrajectoryController
    forward:
      type: forward_command_controller/ForwardCommandController
    gripper:
      type: position_controllers/GripperActionController

/arm_controller:
  ros__parameters:
    joints: [a, b]
    command_interfaces: [position]
    state_interfaces: [position, velocity]
    constraints:
      goal_time: 0.5
      a: {trajectory: 0.2, goal: 0.01}

effort_arm:
  ros__parameters:
    joints: [a, b]
    command_interfaces: [effort]
    gains:
      a: {p: 100.0, i: 0.0, d: 10.0}
      b: {p: 50.0, i: 0.0, d: 5.0}

forward:
  ros__parameters:
    joints: [a, b]
    interface_name: effort

gripper:
  ros__parameters:
    joint: finger
    goal_tolerance: 0.002
";

    #[test]
    fn a_ros2_controller_file_becomes_the_same_controllers() {
        let c = ControllerConfig::from_str(ROS2, "ros2.yaml").unwrap();
        assert_eq!(c.namespace, "");
        let names: Vec<&str> = c.controllers.keys().map(String::as_str).collect();
        assert_eq!(names, ["arm_controller", "effort_arm", "forward/a", "forward/b", "gripper", "joint_state_broadcaster"]);
        // The broadcaster publishes at the controller manager's rate when it has none of its own.
        assert_eq!(c.controllers["joint_state_broadcaster"].kind, "joint_state_controller/JointStateController");
        assert_eq!(c.controllers["joint_state_broadcaster"].publish_rate, Some(500.0));
        let arm = &c.controllers["arm_controller"];
        assert_eq!(arm.kind, "position_controllers/JointTrajectoryController");
        let constraints = arm.constraints.as_ref().unwrap();
        assert_eq!((constraints.goal_time, constraints.joints["a"]), (0.5, JointTolerance { trajectory: 0.2, goal: 0.01 }));
        let effort = &c.controllers["effort_arm"];
        assert_eq!(effort.kind, "effort_controllers/JointTrajectoryController");
        assert_eq!(effort.gains.as_ref().unwrap()["b"].p, 50.0);
        assert_eq!(c.controllers["forward/b"].kind, "effort_controllers/JointEffortController");
        assert_eq!(c.controllers["forward/b"].joint.as_deref(), Some("b"));
        let g = &c.controllers["gripper"];
        assert_eq!(
            (g.kind.as_str(), g.joint.as_deref(), g.goal_tolerance),
            ("position_controllers/GripperActionController", Some("finger"), Some(0.002))
        );
    }

    #[test]
    fn an_unknown_ros2_controller_type_names_the_line_and_what_braco_runs() {
        let bad = ROS2.replace("forward_command_controller/ForwardCommandController", "diff_drive_controller/DiffDriveController");
        let e = ControllerConfig::from_str(&bad, "ros2.yaml").unwrap_err().to_string();
        assert!(e.starts_with("ros2.yaml:10: controller `forward`: unknown type `diff_drive_controller/DiffDriveController`"), "{e}");
        assert!(e.contains("joint_trajectory_controller/JointTrajectoryController"), "{e}");
        let velocity = ROS2.replace("interface_name: effort", "interface_name: velocity");
        let e = ControllerConfig::from_str(&velocity, "ros2.yaml").unwrap_err().to_string();
        assert!(e.contains("controller `forward`") && e.contains("position and effort interfaces"), "{e}");
    }

    #[test]
    fn bad_files_name_the_controller_and_the_line() {
        let typo = PAPER.replace("publish_rate: 50", "publish_rat: 50");
        let e = ControllerConfig::from_str(&typo, "c.yaml").unwrap_err().to_string();
        assert!(e.contains("unknown field `publish_rat`") && e.contains("line 5"), "{e}");
        let kind = PAPER.replace(
            "effort_controllers/JointPositionController\n    joint: 00_to_01",
            "effort_controllers/JointPositionControler\n    joint: 00_to_01",
        );
        let e = ControllerConfig::from_str(&kind, "c.yaml").unwrap_err().to_string();
        assert!(
            e.contains("c.yaml:12: controller `joint2_position_controller`: unknown type `effort_controllers/JointPositionControler`"),
            "{e}"
        );
        let no_rate = PAPER.replace("    publish_rate: 50\n", "");
        let e = ControllerConfig::from_str(&no_rate, "c.yaml").unwrap_err().to_string();
        assert!(e.contains("c.yaml:3: controller `joint_state_controller`: no `publish_rate`"), "{e}");
    }
}
