//! Static gravity load: the effort each joint needs to hold the arm still.

use nalgebra::Vector3;

use braco_robot::Robot;

use crate::{link_poses, KinematicsError};

/// The effort (N·m, or N for prismatic joints) that holds each movable joint still under
/// `gravity` (m/s², root frame), for joint values `q` in [`Robot::movable_joints`] order:
/// `τ_j = −a_j · Σ_{links below j} (c_l − o_j) × m_l g` (the static part of the
/// equations of motion, e.g. Siciliano et al., *Robotics*, §7.2).
pub fn gravity_torques(robot: &Robot, q: &[f64], gravity: Vector3<f64>) -> Result<Vec<f64>, KinematicsError> {
    let poses = link_poses(robot, q)?;
    let movable = robot.movable_joints();
    let mut out = Vec::with_capacity(movable.len());
    for &j in &movable {
        let joint = &robot.joints[j];
        let frame = poses[joint.parent] * joint.origin;
        let axis = frame.rotation * joint.axis.into_inner();
        let origin = frame.translation.vector;
        let mut stack = vec![joint.child];
        let mut tau = 0.0;
        while let Some(l) = stack.pop() {
            if let Some(i) = &robot.links[l].inertial {
                let com = (poses[l] * i.origin).translation.vector;
                let f = gravity * i.mass;
                tau += if joint.kind == braco_robot::JointKind::Prismatic { axis.dot(&f) } else { axis.dot(&(com - origin).cross(&f)) };
            }
            stack.extend(robot.links[l].child_joints.iter().map(|&c| robot.joints[c].child));
        }
        out.push(-tau);
    }
    Ok(out)
}
