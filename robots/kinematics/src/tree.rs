use nalgebra::Isometry3;

use braco_robot::Robot;

use crate::KinematicsError;

/// Every link's pose in the root frame, for the movable joints' values `q` (in
/// [`Robot::movable_joints`] order). Mimic joints follow their leader; fixed joints stay.
pub fn link_poses(robot: &Robot, q: &[f64]) -> Result<Vec<Isometry3<f64>>, KinematicsError> {
    let movable = robot.movable_joints();
    if q.len() != movable.len() {
        return Err(KinematicsError::WrongLength { expected: movable.len(), got: q.len(), names: robot.movable_joint_names().join(", ") });
    }
    let mut value = vec![0.0; robot.joints.len()];
    for (&j, &v) in movable.iter().zip(q) {
        if !v.is_finite() {
            return Err(KinematicsError::NotFinite { joint: robot.joints[j].name.clone(), value: v });
        }
        value[j] = v;
    }
    for j in robot.mimic_joints() {
        let (leader, multiplier, offset) = robot.mimic_leader(j);
        value[j] = multiplier * value[leader] + offset;
    }
    let mut poses = vec![Isometry3::identity(); robot.links.len()];
    let mut stack = vec![robot.root];
    while let Some(link) = stack.pop() {
        for &j in &robot.links[link].child_joints {
            let joint = &robot.joints[j];
            poses[joint.child] = poses[link] * joint.transform(value[j]);
            stack.push(joint.child);
        }
    }
    Ok(poses)
}
