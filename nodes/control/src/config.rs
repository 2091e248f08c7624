//! The ROS controller YAML, as the paper (and every ros_control tutorial) writes it:
//! the top key is the namespace; under it, one entry per controller with its `type`,
//! `joint` and `publish_rate` or `pid: {p, i, d, i_clamp, …}`.
//!
//! braco adds one optional key per effort controller, `gravity_compensation: true`, which
//! adds the static gravity load of the current pose to the PID's effort.

use std::{collections::BTreeMap, path::Path};

use serde::Deserialize;

use crate::pid::Gains;

/// The controller types braco runs.
pub const CONTROLLER_TYPES: &[&str] = &[
    "joint_state_controller/JointStateController",
    "effort_controllers/JointPositionController",
    "effort_controllers/JointVelocityController",
    "effort_controllers/JointEffortController",
    "effort_controllers/JointTrajectoryController",
    "position_controllers/JointPositionController",
];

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
    pub kind: String,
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

    /// Parses controller YAML text; `source` names it in errors.
    pub fn from_str(text: &str, source: &str) -> Result<Self, ConfigError> {
        let top: BTreeMap<String, BTreeMap<String, ControllerSpec>> =
            serde_yaml_ng::from_str(text).map_err(|e| ConfigError::Yaml { file: source.into(), message: e.to_string() })?;
        if top.len() != 1 {
            return Err(ConfigError::Namespace { file: source.into(), found: format!("{} keys ({})", top.len(), top.keys().cloned().collect::<Vec<_>>().join(", ")) });
        }
        let (namespace, controllers) = top.into_iter().next().unwrap_or_default();
        let config = ControllerConfig { namespace, controllers, text: text.to_string(), source: source.into() };
        for (name, spec) in &config.controllers {
            let bad = |problem: String| config.error(name, problem);
            if !CONTROLLER_TYPES.contains(&spec.kind.as_str()) {
                return Err(bad(format!("unknown type `{}`; braco runs: {}", spec.kind, CONTROLLER_TYPES.join(", "))));
            }
            if spec.kind.starts_with("joint_state_controller") {
                match spec.publish_rate {
                    None => return Err(bad("no `publish_rate`: add `publish_rate: 50` (Hz)".into())),
                    Some(r) if !(r > 0.0 && r.is_finite()) => return Err(bad(format!("publish_rate {r} must be a positive number of Hz"))),
                    _ => {}
                }
            } else if spec.kind == "effort_controllers/JointTrajectoryController" {
                let Some(joints) = spec.joints.as_ref().filter(|j| !j.is_empty()) else {
                    return Err(bad("no `joints`: list the URDF joints it drives, e.g. `joints: [base_to_00, 00_to_01, 01_to_02]`".into()));
                };
                let gains = spec.gains.clone().unwrap_or_default();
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
                let needs_pid = !matches!(spec.kind.as_str(), "effort_controllers/JointEffortController" | "position_controllers/JointPositionController");
                if needs_pid && spec.pid.is_none() {
                    return Err(bad("no `pid`: add `pid: {p: 100.0, i: 0.01, d: 10.0}`".into()));
                }
            }
        }
        Ok(config)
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

    #[test]
    fn bad_files_name_the_controller_and_the_line() {
        let typo = PAPER.replace("publish_rate: 50", "publish_rat: 50");
        let e = ControllerConfig::from_str(&typo, "c.yaml").unwrap_err().to_string();
        assert!(e.contains("unknown field `publish_rat`") && e.contains("line 5"), "{e}");
        let kind = PAPER.replace("effort_controllers/JointPositionController\n    joint: 00_to_01", "effort_controllers/JointPositionControler\n    joint: 00_to_01");
        let e = ControllerConfig::from_str(&kind, "c.yaml").unwrap_err().to_string();
        assert!(e.contains("c.yaml:12: controller `joint2_position_controller`: unknown type `effort_controllers/JointPositionControler`"), "{e}");
        let no_rate = PAPER.replace("    publish_rate: 50\n", "");
        let e = ControllerConfig::from_str(&no_rate, "c.yaml").unwrap_err().to_string();
        assert!(e.contains("c.yaml:3: controller `joint_state_controller`: no `publish_rate`"), "{e}");
    }
}
