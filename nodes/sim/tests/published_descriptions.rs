//! The simulator on a description as published (examples/descriptions/gripper_arm): a mimic
//! finger held to its leader, an identified inertia balanced, a massless tool frame folded
//! away; and a moving link without mass refused with its name.

use std::path::Path;

use braco_robot::{Robot, SearchPath};
use braco_sim::{Sim, SimConfig, SimError};

fn gripper_arm() -> Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/descriptions/gripper_arm/urdf/gripper_arm.urdf.xacro");
    Robot::from_file(&path, &SearchPath::default()).unwrap()
}

fn pose_y(sim: &Sim, link: &str) -> f64 {
    sim.link_poses().into_iter().find(|(n, _)| n == link).map(|(_, p)| p.translation.vector.y).unwrap()
}

#[test]
fn the_mimic_finger_follows_its_leader_while_the_gripper_closes_and_opens() {
    let robot = gripper_arm();
    let mut sim = Sim::with_positions(&robot, SimConfig::default(), &[0.0, 0.3, 0.6, 0.0]).unwrap();
    assert_eq!(sim.joint_names(), ["joint1", "joint2", "joint3", "finger_left_joint"]);
    let arm: Vec<String> = ["joint1", "joint2", "joint3"].map(String::from).to_vec();
    sim.set_positions(&arm, &[0.0, 0.3, 0.6]).unwrap();
    for target in [0.02, 0.005] {
        sim.set_positions(&["finger_left_joint".to_string()], &[target]).unwrap();
        for _ in 0..1500 {
            sim.step();
        }
        let q = sim.positions()[3];
        assert!((q - target).abs() < 1e-3, "finger_left at {q}, asked {target}");
        // Both fingers start 0.01 m off the hand's centre line and open along ±y.
        let (l, r) = (pose_y(&sim, "finger_left"), pose_y(&sim, "finger_right"));
        assert!((l + r).abs() < 1e-3, "the mimic finger mirrors the leader: left y {l}, right y {r}");
        assert!((l - (0.01 + target)).abs() < 1e-3, "left y {l}");
    }
}

#[test]
fn a_falling_arm_with_a_balanced_identified_inertia_stays_finite() {
    let mut sim = Sim::with_positions(&gripper_arm(), SimConfig::default(), &[0.0, 1.0, 0.5, 0.0]).unwrap();
    for _ in 0..2000 {
        sim.step();
    }
    assert!(sim.positions().iter().chain(&sim.velocities()).all(|v| v.is_finite()), "{:?}", sim.positions());
    // Gravity pulled the upper arm down to its limit (pi/2) side, not up.
    assert!(sim.positions()[1] > 1.0, "{:?}", sim.positions());
}

#[test]
fn a_moving_link_with_a_negative_mass_is_refused_with_its_name() {
    let text = r#"<robot name="r"><link name="a"/><link name="b"><inertial><mass value="-2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let robot = Robot::from_urdf_str(text, Path::new("r.urdf"), Path::new("."), &SearchPath::default(), true).unwrap();
    let Err(SimError::Robot(e)) = Sim::new(&robot, SimConfig::default()) else { panic!("a negative mass must stop the simulator") };
    assert!(e.contains("<link name=\"b\">") && e.contains("-2 kg"), "{e}");
}
