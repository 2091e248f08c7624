//! Which controllers a robot runs: the built-in files of the built-in robots, and the position
//! controllers the kinematics node's motions command. Used by `launch`, `teach`, `robot check`
//! and `new node`.

use braco_control::config::ControllerConfig;

/// The built-in controller files, by the built-in robot they are tuned for.
const BUILTIN_CONTROL: &[(&str, &str, &str)] = &[
    ("arm_model", "config/demo_control.yaml", include_str!("../../config/demo_control.yaml")),
    ("ur5", "config/ur5_control.yaml", include_str!("../../config/ur5_control.yaml")),
    ("panda", "config/panda_control.yaml", include_str!("../../config/panda_control.yaml")),
];

/// The built-in trajectory controller files (one JointTrajectoryController for the whole arm),
/// by the built-in robot they are tuned for: what `braco grade trajectory` carries a student's
/// trajectories out with.
const BUILTIN_TRAJECTORY: &[(&str, &str, &str)] =
    &[("arm_model", "config/arm_model_trajectory.yaml", include_str!("../../config/arm_model_trajectory.yaml"))];

/// A built-in robot's trajectory controller file, its name and its text; none for any other.
pub(super) fn builtin_trajectory_controllers(robot: &str) -> Option<(&'static str, &'static str)> {
    BUILTIN_TRAJECTORY.iter().find(|(r, _, _)| *r == robot).map(|(_, file, text)| (*file, *text))
}

/// The trajectory controller of `config` that drives every joint of `chain` (in any order).
pub(super) fn trajectory_controller_of(chain: &braco_kinematics::Chain, config: &ControllerConfig) -> Option<String> {
    let names = chain.joint_names();
    config.trajectory_controllers().find(|(_, joints)| names.iter().all(|n| joints.contains(n))).map(|(name, _)| name.to_string())
}

/// The position controller of each joint of `chain`, in chain order: what the kinematics
/// node's fk/goal and ik/goal command. None if a joint has none.
pub(super) fn motion_controllers(chain: &braco_kinematics::Chain, controllers: Option<&ControllerConfig>) -> Option<Vec<String>> {
    chain.joint_names().iter().map(|j| controllers?.position_controller_of(j).map(str::to_string)).collect()
}

/// The built-in controllers of a built-in robot (by its URDF name); none for any other robot.
pub(super) fn builtin_controllers(robot: &str) -> anyhow::Result<Option<ControllerConfig>> {
    match BUILTIN_CONTROL.iter().find(|(r, _, _)| *r == robot) {
        Some((_, file, text)) => Ok(Some(ControllerConfig::from_str(text, &format!("{file} (built in)"))?)),
        None => Ok(None),
    }
}
