//! What ROS 2's `robot_state_publisher` publishes, from the description and the joint states:
//! one transform per joint, parent link to child link. Plain Rust, no Zenoh.
//!
//! Fixed joints go on `/tf_static` once; the others on `/tf` with every joint state, at its
//! stamp. A mimic joint follows its leader (`q = multiplier · q_leader + offset`); a joint that
//! the joint states do not name, and that mimics none they name, is left out, as
//! `robot_state_publisher` leaves it (rviz2 then shows its link as having no transform).
//! Floating and planar joints have no single position: left out too.

use braco_msgs::JointState;
use braco_robot::{JointKind, Robot};
use braco_ros2::ros::{Header, Quaternion, Time, Transform, TransformStamped, Vector3};
use nalgebra::Isometry3;

/// A joint's transform, as a TF message carries it.
fn stamped(stamp: f64, parent: &str, child: &str, t: &Isometry3<f64>) -> TransformStamped {
    let q = t.rotation.quaternion();
    TransformStamped {
        header: Header { stamp: Time::from_secs(stamp), frame_id: parent.to_string() },
        child_frame_id: child.to_string(),
        transform: Transform {
            translation: Vector3 { x: t.translation.x, y: t.translation.y, z: t.translation.z },
            rotation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
        },
    }
}

/// The description's joints as TF needs them.
#[derive(Debug, Clone)]
pub struct RobotState {
    /// `(parent, child, origin)` of every fixed joint.
    fixed: Vec<(String, String, Isometry3<f64>)>,
    /// Every joint with one degree of freedom, and whom it takes its position from.
    moving: Vec<Moving>,
}

#[derive(Debug, Clone)]
struct Moving {
    joint: braco_robot::Joint,
    parent: String,
    child: String,
    /// The joint whose position this one follows (itself unless it mimics), and how.
    leader: String,
    multiplier: f64,
    offset: f64,
}

impl RobotState {
    /// The transforms of `robot`'s joints.
    pub fn new(robot: &Robot) -> RobotState {
        let link = |id: usize| robot.links[id].name.clone();
        let mut fixed = Vec::new();
        let mut moving = Vec::new();
        for (id, j) in robot.joints.iter().enumerate() {
            match j.kind {
                JointKind::Fixed => fixed.push((link(j.parent), link(j.child), j.origin)),
                JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => {
                    let (leader, multiplier, offset) = robot.mimic_leader(id);
                    moving.push(Moving {
                        joint: j.clone(),
                        parent: link(j.parent),
                        child: link(j.child),
                        leader: robot.joints[leader].name.clone(),
                        multiplier,
                        offset,
                    });
                }
                JointKind::Floating | JointKind::Planar => {}
            }
        }
        RobotState { fixed, moving }
    }

    /// The fixed joints' transforms (`/tf_static`), stamped `stamp`.
    pub fn static_transforms(&self, stamp: f64) -> Vec<TransformStamped> {
        self.fixed.iter().map(|(parent, child, t)| stamped(stamp, parent, child, t)).collect()
    }

    /// The moving joints' transforms at `state` (`/tf`), at its stamp: each joint at its own
    /// position in `state`, or its leader's through the mimic relation.
    pub fn transforms(&self, state: &JointState) -> Vec<TransformStamped> {
        let position = |name: &str| state.name.iter().position(|n| n == name).and_then(|i| state.position.get(i).copied());
        self.moving
            .iter()
            .filter_map(|m| {
                let q = position(&m.joint.name).or_else(|| position(&m.leader).map(|q| m.multiplier * q + m.offset))?;
                Some(stamped(state.stamp, &m.parent, &m.child, &m.joint.transform(q)))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Robot {
        Robot::load("arm_model").unwrap()
    }

    /// Composed from the root, the transforms put every link where braco's FK puts it, on
    /// an arm and on a gripper whose second finger mimics the first.
    #[test]
    fn composed_down_the_tree_the_transforms_put_every_link_where_fk_does() {
        for name in ["arm_model", "ur5", "panda"] {
            let robot = Robot::load(name).unwrap();
            let state = RobotState::new(&robot);
            let names = robot.movable_joint_names();
            let q: Vec<f64> = (0..names.len()).map(|i| 0.1 + 0.05 * i as f64).collect();
            let js = JointState { stamp: 1.25, name: names, position: q.clone(), ..Default::default() };
            let moving = state.transforms(&js);
            assert!(moving.iter().all(|t| t.header.stamp == Time { sec: 1, nanosec: 250_000_000 }));
            let mut all = state.static_transforms(0.0);
            all.extend(moving);
            assert_eq!(all.len(), robot.joints.len(), "{name}: one transform per joint");
            let poses = braco_ros2::TfTree::new().update(&all);
            let fk = braco_kinematics::link_poses(&robot, &q).unwrap();
            for (link, pose) in poses.name.iter().zip(&poses.pose) {
                let want = &fk[robot.link_id(link).unwrap()];
                let p = pose.position;
                let d = (nalgebra::Vector3::new(p.x, p.y, p.z) - want.translation.vector).norm();
                assert!(d < 1e-9, "{name}: {link} is {d} m from where FK puts it");
            }
        }
    }

    #[test]
    fn a_joint_the_states_do_not_name_is_left_out() {
        let robot = arm();
        let state = RobotState::new(&robot);
        let names = robot.movable_joint_names();
        let js = JointState { stamp: 0.0, name: vec![names[0].clone()], position: vec![0.1], ..Default::default() };
        assert_eq!(state.transforms(&js).len(), 1);
    }
}
