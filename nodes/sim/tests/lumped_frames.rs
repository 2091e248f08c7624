//! A dummy frame on a fixed joint, as the LeRobot SO-101's `gripper_frame_link` is published
//! (mass 1e-9 kg, an all-zero inertia): lumped into its parent as Gazebo does, so the arm
//! simulates, and `robot check` names the lumped links. The description is written here, in
//! that pattern, not copied.

use std::path::Path;

use braco_robot::{Robot, SearchPath};
use braco_sim::{Sim, SimConfig};

/// Two links on revolute joints and a tool frame of no inertia on a fixed joint.
const SO101_PATTERN: &str = r#"<?xml version="1.0"?>
<robot name="tiny_arm">
  <link name="base"><inertial><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="3"/></joint>
  <link name="upper"><inertial><origin xyz="0 0 0.05"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="2e-5"/></inertial></link>
  <joint name="wrist" type="revolute"><parent link="upper"/><child link="gripper"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="3" velocity="3"/></joint>
  <link name="gripper"><inertial><origin xyz="0 0 0.02"/><mass value="0.05"/><inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="gripper_frame_joint" type="fixed"><parent link="gripper"/><child link="gripper_frame_link"/><origin xyz="0 0 0.06"/></joint>
  <link name="gripper_frame_link"><inertial><origin xyz="0 0 0"/><mass value="1e-9"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>
"#;

fn robot(text: &str) -> Robot {
    let path = Path::new("tiny_arm.urdf");
    Robot::from_urdf_str(text, path, Path::new("."), &SearchPath::default(), true).unwrap()
}

#[test]
fn a_massless_tool_frame_on_a_fixed_joint_is_lumped_and_the_arm_simulates() {
    let arm = robot(SO101_PATTERN);
    arm.fit_for_simulation().unwrap();
    assert_eq!(arm.lumped_links(), [("gripper_frame_link", "gripper")]);
    // Its frame stays: the default tip is the tool frame.
    assert_eq!(arm.links[arm.end_effector()].name, "gripper_frame_link");
    let mut sim = Sim::with_positions(&arm, SimConfig::default(), &[0.3, -0.2]).unwrap();
    for _ in 0..500 {
        sim.step();
    }
    assert!(sim.positions().iter().chain(&sim.velocities()).all(|v| v.is_finite()), "{:?}", sim.positions());
    let tool = sim.link_poses().into_iter().find(|(n, _)| n == "gripper_frame_link").map(|(_, p)| p);
    assert!(tool.is_some_and(|p| p.translation.vector.iter().all(|v| v.is_finite())));
}

#[test]
fn the_same_frame_on_a_moving_joint_is_still_refused_naming_it() {
    let moving = SO101_PATTERN.replace(
        r#"type="fixed"><parent link="gripper"/>"#,
        r#"type="revolute"><parent link="gripper"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
    );
    let e = robot(&moving).fit_for_simulation().unwrap_err().to_string();
    assert!(e.contains("gripper_frame_link") && e.contains("not positive definite"), "{e}");
}
