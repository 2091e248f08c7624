//! TF as braco carries it: ROS publishes each link in its parent's frame, braco every link in
//! the world frame (`LinkPoses`). [`TfTree`] keeps the latest transform of each frame, as a
//! TF buffer does without history, and composes them down from each root.

use std::collections::BTreeMap;

use braco_msgs as b;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use crate::{ros, WORLD_FRAME};

/// The latest transform of every frame, by child frame.
#[derive(Debug, Default, Clone)]
pub struct TfTree {
    parent_of: BTreeMap<String, (String, Isometry3<f64>)>,
}

impl TfTree {
    /// An empty tree.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes a `TFMessage`'s transforms and gives every frame's pose in its tree's root, the
    /// root itself included (at the identity) unless it is braco's `world`. Frames whose
    /// parents form a loop are left out. The stamp is the newest of the message's.
    pub fn update(&mut self, transforms: &[ros::TransformStamped]) -> b::LinkPoses {
        let mut stamp: f64 = 0.0;
        for t in transforms {
            stamp = stamp.max(t.header.stamp.as_secs());
            let (tr, r) = (t.transform.translation, t.transform.rotation);
            let rotation = UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z));
            let pose = Isometry3::from_parts(Translation3::new(tr.x, tr.y, tr.z), rotation);
            self.parent_of.insert(t.child_frame_id.clone(), (t.header.frame_id.clone(), pose));
        }
        let mut poses = b::LinkPoses { stamp, ..Default::default() };
        let roots: std::collections::BTreeSet<&String> =
            self.parent_of.values().map(|(p, _)| p).filter(|p| !self.parent_of.contains_key(*p)).collect();
        for root in roots {
            if root != WORLD_FRAME {
                poses.name.push(root.clone());
                poses.pose.push(b::Pose::default());
            }
        }
        for child in self.parent_of.keys() {
            if let Some(pose) = self.in_root(child) {
                poses.name.push(child.clone());
                poses.pose.push(b::Pose::from(&pose));
            }
        }
        poses
    }

    /// `frame`'s pose in its root, or `None` on a loop.
    fn in_root(&self, frame: &str) -> Option<Isometry3<f64>> {
        let mut pose = Isometry3::identity();
        let mut at = frame;
        for _ in 0..=self.parent_of.len() {
            match self.parent_of.get(at) {
                Some((parent, local)) => {
                    pose = local * pose;
                    at = parent;
                }
                None => return Some(pose),
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tf(parent: &str, child: &str, x: f64, yaw: f64) -> ros::TransformStamped {
        let (s, c) = (yaw / 2.0).sin_cos();
        ros::TransformStamped {
            header: ros::Header { stamp: ros::Time::from_secs(1.0), frame_id: parent.into() },
            child_frame_id: child.into(),
            transform: ros::Transform {
                translation: ros::Vector3 { x, y: 0.0, z: 0.0 },
                rotation: ros::Quaternion { x: 0.0, y: 0.0, z: s, w: c },
            },
        }
    }

    #[test]
    fn a_chain_of_parent_frames_poses_every_link_in_the_root() {
        let mut tree = TfTree::new();
        let poses = tree.update(&[tf("base_link", "upper", 1.0, std::f64::consts::FRAC_PI_2), tf("upper", "tip", 1.0, 0.0)]);
        assert_eq!(poses.name, ["base_link", "tip", "upper"]);
        let tip = poses.pose[1].position;
        assert!((tip.x - 1.0).abs() < 1e-12 && (tip.y - 1.0).abs() < 1e-12, "{tip:?}");
        // A later message moves one frame; the others keep their last transform.
        let poses = tree.update(&[tf("base_link", "upper", 2.0, 0.0)]);
        assert!((poses.pose[1].position.x - 3.0).abs() < 1e-12);
    }

    #[test]
    fn braco_s_own_world_frame_is_not_a_link_and_loops_are_left_out() {
        let mut tree = TfTree::new();
        let poses = tree.update(&[tf(WORLD_FRAME, "base", 0.0, 0.0), tf("a", "b", 1.0, 0.0), tf("b", "a", 1.0, 0.0)]);
        assert_eq!(poses.name, ["base"]);
    }
}
