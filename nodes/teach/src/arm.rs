//! What the panel knows of the arm, and checks before anything is sent: its joints and their
//! limits, the controller that moves each, its grippers, its DH table; the tip pose and the
//! manipulability of a joint vector. Plain functions of the robot model, no network.

use std::{collections::BTreeMap, sync::Arc};

use braco_kinematics::{dh, Chain, ChainJointKind};
use braco_robot::Robot;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

/// A typed value, a target or a request the panel refuses, in words a student can act on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refused {
    /// A joint value outside the joint's URDF limits.
    #[error("{joint}: {value} {unit} is outside its limits [{lower}, {upper}] {unit}; nothing was sent")]
    OutOfLimits {
        /// The joint.
        joint: String,
        /// As typed.
        value: f64,
        /// rad or m.
        lower: f64,
        /// rad or m.
        upper: f64,
        /// `rad` or `m`.
        unit: &'static str,
    },
    /// A value that is not a number.
    #[error("{what}: `{value}` is not a number; nothing was sent")]
    NotANumber {
        /// The joint or the coordinate.
        what: String,
        /// As received.
        value: String,
    },
    /// A joint the arm does not have.
    #[error("the arm has no joint `{joint}`; its joints are: {known}")]
    UnknownJoint {
        /// As received.
        joint: String,
        /// The chain's joints and grippers.
        known: String,
    },
    /// Not one value per joint.
    #[error("{got} joint values for {expected} joints ({names}); nothing was sent")]
    WrongCount {
        /// As received.
        got: usize,
        /// The chain's.
        expected: usize,
        /// The chain's joints, root to tip.
        names: String,
    },
    /// A joint without a position controller: nothing would carry a command out.
    #[error("{joint} has no position controller in this launch, so the panel cannot move it")]
    NoController {
        /// The joint.
        joint: String,
    },
    /// The page is the teacher's view of a student's arm.
    #[error("this page is read-only (the teacher's view of {namespace}); it watches, it does not drive")]
    ReadOnly {
        /// The arm's namespace.
        namespace: String,
    },
}

/// One joint of the chain, as the page shows it.
#[derive(Debug, Clone, Serialize)]
pub struct JointInfo {
    /// The URDF joint.
    pub name: String,
    /// `revolute` or `prismatic`.
    pub kind: &'static str,
    /// rad or m; for a continuous joint −π (the slider's end; any value is accepted).
    pub lower: f64,
    /// rad or m; for a continuous joint +π.
    pub upper: f64,
    /// Whether the joint is continuous.
    pub continuous: bool,
    /// The position controller that moves it (`<controller>/command`), if the launch has one.
    pub controller: Option<String>,
    /// Else the trajectory controller whose joints it is among (`<controller>/command`, a
    /// `JointTrajectory`), if the launch has one.
    pub trajectory: Option<String>,
    /// rad/s or m/s, the URDF's velocity limit (+∞ where it gives none).
    pub velocity: f64,
}

/// A trajectory controller and its joints, in its order.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectoryInfo {
    /// The controller.
    pub controller: String,
    /// Its joints.
    pub joints: Vec<String>,
}

/// A move sent as a trajectory takes this fraction of the joints' velocity limits, and at
/// least [`MIN_MOVE`] s: gentle enough for the controller's path tolerance.
const MOVE_SPEED: f64 = 0.5;
/// s.
const MIN_MOVE: f64 = 0.5;

/// A gripper controller and its finger joint.
#[derive(Debug, Clone, Serialize)]
pub struct GripperInfo {
    /// The controller (`<controller>/command`, `<controller>/result`).
    pub controller: String,
    /// Its finger joint.
    pub joint: String,
    /// m or rad.
    pub lower: f64,
    /// m or rad.
    pub upper: f64,
}

/// One row of the DH table, as the page shows it (standard convention).
#[derive(Debug, Clone, Serialize)]
pub struct DhRowInfo {
    /// The joint.
    pub joint: String,
    /// m.
    pub a: f64,
    /// rad.
    pub alpha: f64,
    /// m (a prismatic joint's offset).
    pub d: f64,
    /// rad (a revolute joint's offset).
    pub theta: f64,
}

/// The tip's pose in the world frame.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TipPose {
    /// m.
    pub position: [f64; 3],
    /// `[x, y, z, w]`.
    pub orientation: [f64; 4],
    /// rad, roll–pitch–yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`, as URDF's `rpy`).
    pub rpy: [f64; 3],
}

/// Which controller drives which joint: where the page sends what. The launch fills it from
/// the controller YAML (the CLI's `teach` reads the file with `braco-control`); a robot with
/// no controllers has none, and the page only watches it.
#[derive(Debug, Clone, Default)]
pub struct Drives {
    /// Joint → its position controller (`Float64` on `<controller>/command`).
    pub position: BTreeMap<String, String>,
    /// Trajectory controller → its joints, in its order (`JointTrajectory` on
    /// `<controller>/command`).
    pub trajectories: Vec<(String, Vec<String>)>,
    /// Gripper controller → its finger joint (`Float64` on `<controller>/command`).
    pub grippers: Vec<(String, String)>,
}

/// The arm the panel drives: its chain, controllers and grippers.
#[derive(Debug, Clone)]
pub struct Arm {
    chain: Chain,
    joints: Vec<JointInfo>,
    grippers: Vec<GripperInfo>,
    trajectories: Vec<TrajectoryInfo>,
    dh: Vec<DhRowInfo>,
    solver: String,
    robot: String,
    /// [`Arm::home`], chain order.
    home: Vec<f64>,
}

/// rad, where a continuous joint's slider ends.
const CONTINUOUS_SPAN: f64 = std::f64::consts::PI;

impl Arm {
    /// The arm of `robot` (its chain to the end effector), driven as `drives` says.
    pub fn new(robot: &Arc<Robot>, drives: &Drives) -> Result<Arm, braco_kinematics::KinematicsError> {
        let chain = Chain::new(robot, None)?;
        let trajectories: Vec<TrajectoryInfo> = drives
            .trajectories
            .iter()
            .map(|(controller, joints)| TrajectoryInfo { controller: controller.clone(), joints: joints.clone() })
            .collect();
        let joints: Vec<JointInfo> = chain
            .joints()
            .iter()
            .map(|j| JointInfo {
                name: j.name.clone(),
                kind: match j.kind {
                    ChainJointKind::Revolute => "revolute",
                    ChainJointKind::Prismatic => "prismatic",
                },
                lower: if j.continuous { -CONTINUOUS_SPAN } else { j.lower },
                upper: if j.continuous { CONTINUOUS_SPAN } else { j.upper },
                continuous: j.continuous,
                controller: drives.position.get(&j.name).cloned(),
                trajectory: trajectories.iter().find(|t| t.joints.contains(&j.name)).map(|t| t.controller.clone()),
                velocity: j.velocity,
            })
            .collect();
        let grippers = drives
            .grippers
            .iter()
            .filter_map(|(controller, joint)| {
                let limits = &robot.joints[robot.joint_id(joint)?].limits;
                Some(GripperInfo { controller: controller.clone(), joint: joint.clone(), lower: limits.lower, upper: limits.upper })
            })
            .collect();
        let table = dh::standard(&chain);
        let dh = table.rows.iter().map(|r| DhRowInfo { joint: r.joint.clone(), a: r.a, alpha: r.alpha, d: r.d, theta: r.theta }).collect();
        let solver = braco_kinematics::ik::Solver::for_chain(&chain).describe();
        let (names, initial) = (robot.movable_joint_names(), robot.initial_positions());
        let home = joints
            .iter()
            .map(|j| {
                let given = names.iter().position(|n| *n == j.name).and_then(|k| initial.get(k).copied());
                given.unwrap_or(0.0).clamp(j.lower, j.upper)
            })
            .collect();
        Ok(Arm { chain, joints, grippers, trajectories, dh, solver, robot: robot.name.clone(), home })
    }

    /// The chain's joints, root to tip.
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// The grippers.
    pub fn grippers(&self) -> &[GripperInfo] {
        &self.grippers
    }

    /// The trajectory controllers.
    pub fn trajectories(&self) -> &[TrajectoryInfo] {
        &self.trajectories
    }

    /// One point per trajectory controller that moves a joint of `to` (chain order), each
    /// timed at [`MOVE_SPEED`] of the joints' velocity limits from `from`; joints of the
    /// controller outside the chain keep their value in `others` (name → rad or m).
    pub fn trajectories_to(
        &self,
        from: &[f64],
        to: &[f64],
        others: &dyn Fn(&str) -> Option<f64>,
    ) -> Vec<(String, braco_msgs::JointTrajectory)> {
        let mut out = Vec::new();
        for t in &self.trajectories {
            let mut duration = MIN_MOVE;
            let mut positions = Vec::new();
            let mut moves_one = false;
            for name in &t.joints {
                match self.joints.iter().position(|j| j.name == *name) {
                    Some(i) => {
                        moves_one = true;
                        positions.push(to[i]);
                        let v = self.joints[i].velocity;
                        if v.is_finite() && v > 0.0 {
                            duration = duration.max((to[i] - from[i]).abs() / (MOVE_SPEED * v));
                        }
                    }
                    None => positions.push(others(name).unwrap_or(0.0)),
                }
            }
            if moves_one {
                let point = braco_msgs::JointTrajectoryPoint { positions, time_from_start: duration, ..Default::default() };
                out.push((
                    t.controller.clone(),
                    braco_msgs::JointTrajectory { stamp: 0.0, joint_names: t.joints.clone(), points: vec![point] },
                ));
            }
        }
        out
    }

    /// The DH table (standard convention).
    pub fn dh(&self) -> &[DhRowInfo] {
        &self.dh
    }

    /// The IK solver braco picks for this chain, in words.
    pub fn solver(&self) -> &str {
        &self.solver
    }

    /// The robot's name (the URDF's).
    pub fn robot(&self) -> &str {
        &self.robot
    }

    /// Degrees of freedom of the chain.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joint `name`, with its index in the chain.
    pub fn joint(&self, name: &str) -> Result<(usize, &JointInfo), Refused> {
        self.joints.iter().enumerate().find(|(_, j)| j.name == name).ok_or_else(|| Refused::UnknownJoint {
            joint: name.to_string(),
            known: self
                .joints
                .iter()
                .map(|j| j.name.as_str())
                .chain(self.grippers.iter().map(|g| g.joint.as_str()))
                .collect::<Vec<_>>()
                .join(", "),
        })
    }

    /// Refuses a value outside the joint's limits (a continuous joint takes any finite value).
    pub fn check_value(&self, joint: &JointInfo, value: f64) -> Result<(), Refused> {
        if !value.is_finite() {
            return Err(Refused::NotANumber { what: joint.name.clone(), value: value.to_string() });
        }
        // The slider's ends are the limits themselves: a value typed to the printed digits is in.
        const TYPED: f64 = 1e-9;
        if !joint.continuous && (value < joint.lower - TYPED || value > joint.upper + TYPED) {
            let unit = if joint.kind == "prismatic" { "m" } else { "rad" };
            return Err(Refused::OutOfLimits { joint: joint.name.clone(), value, lower: joint.lower, upper: joint.upper, unit });
        }
        Ok(())
    }

    /// Refuses a joint vector of the wrong length or with a value outside a limit.
    pub fn check_joints(&self, q: &[f64]) -> Result<(), Refused> {
        if q.len() != self.joints.len() {
            return Err(Refused::WrongCount {
                got: q.len(),
                expected: self.joints.len(),
                names: self.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", "),
            });
        }
        self.joints.iter().zip(q).try_for_each(|(j, v)| self.check_value(j, *v))
    }

    /// The gripper of `controller`, and a check of its value.
    pub fn check_gripper(&self, controller: &str, value: f64) -> Result<&GripperInfo, Refused> {
        let g = self.grippers.iter().find(|g| g.controller == controller).ok_or_else(|| Refused::UnknownJoint {
            joint: controller.to_string(),
            known: self.grippers.iter().map(|g| g.controller.as_str()).collect::<Vec<_>>().join(", "),
        })?;
        if !value.is_finite() || value < g.lower - 1e-9 || value > g.upper + 1e-9 {
            return Err(Refused::OutOfLimits { joint: g.joint.clone(), value, lower: g.lower, upper: g.upper, unit: "m or rad" });
        }
        Ok(g)
    }

    /// The home position: where the simulator starts the arm (the description's
    /// `<ros2_control>` initial values, the built-in Panda's "ready" pose), else every joint
    /// at 0; a value outside a joint's limits is taken to the nearest limit.
    pub fn home(&self) -> Vec<f64> {
        self.home.clone()
    }

    /// The chain's joint values in `names`/`positions` (a JointState), chain order; None if
    /// one is missing.
    pub fn chain_positions(&self, names: &[String], positions: &[f64]) -> Option<Vec<f64>> {
        self.joints.iter().map(|j| names.iter().position(|n| *n == j.name).and_then(|i| positions.get(i).copied())).collect()
    }

    /// The tip's pose for `q` (chain order; the caller checked its length).
    pub fn tip(&self, q: &[f64]) -> TipPose {
        let t = self.chain.fk_unchecked(q);
        let p = t.translation.vector;
        let r = t.rotation;
        let (roll, pitch, yaw) = r.euler_angles();
        TipPose { position: [p.x, p.y, p.z], orientation: [r.i, r.j, r.k, r.w], rpy: [roll, pitch, yaw] }
    }

    /// Yoshikawa's manipulability `√det(J Jᵀ)` at `q` (0 at a singularity).
    pub fn manipulability(&self, q: &[f64]) -> f64 {
        self.chain.manipulability(q).unwrap_or(0.0)
    }

    /// m: how far the tip at `q` (FK) is from `target`.
    pub fn fk_distance(&self, q: &[f64], target: &[f64; 3]) -> f64 {
        (self.chain.fk_unchecked(q).translation.vector - Vector3::from(*target)).norm()
    }
}

/// `[x, y, z, w]` of a roll–pitch–yaw (rad), as URDF's `rpy`.
pub fn quaternion_of_rpy(rpy: [f64; 3]) -> [f64; 4] {
    let q = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    [q.i, q.j, q.k, q.w]
}

#[cfg(test)]
mod tests {
    use super::*;

    use braco_control::config::ControllerConfig;

    /// What the launch gives the page (the CLI's `drives`).
    fn drives(c: &ControllerConfig) -> Drives {
        // The first controller of a joint, as the file lists them (by name), drives it.
        let mut position = std::collections::BTreeMap::new();
        for (name, spec) in c.position_controllers() {
            if let Some(joint) = &spec.joint {
                position.entry(joint.clone()).or_insert_with(|| name.to_string());
            }
        }
        Drives {
            position,
            trajectories: c.trajectory_controllers().map(|(n, j)| (n.to_string(), j.to_vec())).collect(),
            grippers: c.gripper_controllers().map(|(n, j)| (n.to_string(), j.to_string())).collect(),
        }
    }

    fn demo() -> Arm {
        let robot = Arc::new(braco_robot::Robot::builtin("arm_model").unwrap());
        let text = include_str!("../../../config/demo_control.yaml");
        let controllers = ControllerConfig::from_str(text, "config/demo_control.yaml").unwrap();
        Arm::new(&robot, &drives(&controllers)).unwrap()
    }

    #[test]
    fn a_typed_value_outside_a_joint_limit_is_refused_naming_the_joint_and_its_limits() {
        let arm = demo();
        let (_, j) = arm.joint(&arm.joints()[1].name.clone()).unwrap();
        let e = arm.check_value(j, j.upper + 0.5).unwrap_err().to_string();
        assert!(e.contains(&j.name) && e.contains("outside its limits") && e.contains("nothing was sent"), "{e}");
        assert!(arm.check_value(j, j.upper).is_ok(), "the limit itself is in");
        let e = arm.check_joints(&[0.0]).unwrap_err().to_string();
        assert!(e.contains("1 joint values for 3 joints"), "{e}");
        let e = arm.joint("elbow").unwrap_err().to_string();
        assert!(e.contains("no joint `elbow`") && e.contains(&arm.joints()[0].name), "{e}");
    }

    #[test]
    fn every_joint_of_the_demo_arm_has_its_position_controller_and_a_dh_row() {
        let arm = demo();
        assert_eq!(arm.dof(), 3);
        assert!(arm.joints().iter().all(|j| j.controller.is_some()), "{:?}", arm.joints());
        assert_eq!(arm.dh().len(), 3);
        assert!(arm.grippers().is_empty());
        let home = arm.home();
        assert!(arm.check_joints(&home).is_ok());
    }

    #[test]
    fn home_is_where_the_simulator_starts_the_arm() {
        assert_eq!(demo().home(), [0.0; 3]);
        let robot = Arc::new(braco_robot::Robot::builtin("panda").unwrap());
        let text = include_str!("../../../config/panda_control.yaml");
        let controllers = ControllerConfig::from_str(text, "config/panda_control.yaml").unwrap();
        let panda = Arm::new(&robot, &drives(&controllers)).unwrap();
        assert_eq!(panda.home(), robot.initial_positions());
        assert!(panda.check_joints(&panda.home()).is_ok());
    }

    #[test]
    fn a_move_of_trajectory_controlled_joints_is_one_point_timed_by_the_slowest_joint() {
        let robot = Arc::new(braco_robot::Robot::builtin("arm_model").unwrap());
        let text = include_str!("../../../config/arm_model_trajectory.yaml");
        let controllers = ControllerConfig::from_str(text, "config/arm_model_trajectory.yaml").unwrap();
        let arm = Arm::new(&robot, &drives(&controllers)).unwrap();
        assert!(arm.joints().iter().all(|j| j.controller.is_none() && j.trajectory.as_deref() == Some("arm_controller")));
        let v = arm.joints()[0].velocity;
        let moves = arm.trajectories_to(&[0.0, 0.0, 0.0], &[2.0, 0.1, 0.0], &|_| None);
        assert_eq!(moves.len(), 1);
        let (controller, t) = &moves[0];
        assert_eq!(controller, "arm_controller");
        assert_eq!(t.joint_names, ["base_to_00", "00_to_01", "01_to_02"]);
        assert_eq!(t.points.len(), 1);
        assert_eq!(t.points[0].positions, [2.0, 0.1, 0.0]);
        // Joint 0 moves farthest: 2 rad at half its velocity limit.
        assert!((t.points[0].time_from_start - (2.0 / (MOVE_SPEED * v)).max(MIN_MOVE)).abs() < 1e-12, "{t:?}");
        assert!(arm.trajectories_to(&[0.0; 3], &[0.0; 3], &|_| None)[0].1.points[0].time_from_start >= MIN_MOVE);
    }

    #[test]
    fn the_tip_pose_round_trips_its_roll_pitch_yaw() {
        let arm = demo();
        let tip = arm.tip(&[0.3, -0.2, 0.5]);
        let q = quaternion_of_rpy(tip.rpy);
        let dot: f64 = q.iter().zip(&tip.orientation).map(|(a, b)| a * b).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-12, "{q:?} vs {:?}", tip.orientation);
        assert!(arm.manipulability(&[0.3, -0.2, 0.5]) > 0.0);
        assert!(arm.fk_distance(&[0.3, -0.2, 0.5], &tip.position) < 1e-12);
    }
}
