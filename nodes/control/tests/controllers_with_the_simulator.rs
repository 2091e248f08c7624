//! The controllers driving the simulator directly (plain Rust, no Zenoh): each type does what
//! ros_controllers' does.

use braco_control::{config::ControllerConfig, ControllerManager};
use braco_msgs::JointState;
use braco_robot::{Robot, SearchPath};
use braco_sim::{Sim, SimConfig, STANDARD_GRAVITY};
use nalgebra::Vector3;

fn g() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
}

fn state(sim: &Sim) -> JointState {
    JointState { stamp: sim.time(), name: sim.joint_names(), position: sim.positions(), velocity: sim.velocities(), effort: vec![] }
}

/// Runs `seconds` of closed loop; returns the last state.
fn run(sim: &mut Sim, cm: &mut ControllerManager, seconds: f64) -> JointState {
    while sim.time() < seconds - 1e-12 {
        let out = cm.update(&state(sim)).unwrap();
        sim.set_all_efforts(&out.efforts).unwrap();
        sim.step();
    }
    state(sim)
}

fn arm(yaml: &str, q0: &[f64]) -> (Sim, ControllerManager) {
    let robot = Robot::builtin("arm_model").unwrap();
    let cm = ControllerManager::new(&robot, &ControllerConfig::from_str(yaml, "test.yaml").unwrap(), g()).unwrap();
    (Sim::with_positions(&robot, SimConfig::default(), q0).unwrap(), cm)
}

const DEMO: &str = include_str!("../../../config/demo_control.yaml");

#[test]
fn a_position_controller_holds_where_it_starts_until_commanded() {
    let (mut sim, mut cm) = arm(DEMO, &[0.1, 0.4, 0.5]);
    let s = run(&mut sim, &mut cm, 1.0);
    for (q, start) in s.position.iter().zip([0.1, 0.4, 0.5]) {
        assert!((q - start).abs() < 1e-3, "{:?}", s.position);
    }
}

#[test]
fn commands_beyond_the_urdf_limits_are_clamped_to_them() {
    let (mut sim, mut cm) = arm(DEMO, &[0.0, 0.3, 0.6]);
    assert_eq!(cm.set_command("joint2_position_controller", 5.0).unwrap(), 1.57);
    let s = run(&mut sim, &mut cm, 6.0);
    assert!((s.position[1] - 1.57).abs() < 2e-3, "{:?}", s.position);
    assert!(cm.set_command("joint2_position_controller", f64::NAN).unwrap_err().to_string().contains("not a finite number"));
    assert!(cm
        .set_command("joint9_position_controller", 0.0)
        .unwrap_err()
        .to_string()
        .contains("no controller `joint9_position_controller`"));
}

#[test]
fn a_velocity_controller_tracks_its_velocity() {
    let yaml = "arm_model:\n  yaw:\n    type: effort_controllers/JointVelocityController\n    joint: base_to_00\n    pid: {p: 2000.0, i: 0.0, d: 0.0}\n  shoulder:\n    type: effort_controllers/JointPositionController\n    joint: 00_to_01\n    pid: {p: 3000.0, d: 700.0}\n    gravity_compensation: true\n  elbow:\n    type: effort_controllers/JointPositionController\n    joint: 01_to_02\n    pid: {p: 3000.0, d: 700.0}\n    gravity_compensation: true\n";
    let (mut sim, mut cm) = arm(yaml, &[0.0, 0.3, 0.6]);
    cm.set_command("yaw", 0.3).unwrap();
    let s = run(&mut sim, &mut cm, 2.0);
    assert!((s.velocity[0] - 0.3).abs() < 0.01, "{:?}", s.velocity);
}

#[test]
fn an_effort_controller_passes_its_effort_through() {
    let yaml = "arm_model:\n  yaw:\n    type: effort_controllers/JointEffortController\n    joint: base_to_00\n";
    let (mut sim, mut cm) = arm(yaml, &[0.0, 0.0, 0.0]);
    cm.set_command("yaw", 42.0).unwrap();
    let out = cm.update(&state(&sim)).unwrap();
    assert_eq!(out.efforts, [42.0, 0.0, 0.0]);
    sim.set_all_efforts(&out.efforts).unwrap();
    sim.step();
    assert_eq!(sim.applied_efforts()[0], 42.0);
}

#[test]
fn a_continuous_joint_turns_the_short_way() {
    let urdf = r#"<robot name="wheel"><link name="base"/>
      <link name="wheel"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <joint name="spin" type="continuous"><parent link="base"/><child link="wheel"/><axis xyz="0 0 1"/><limit effort="100" velocity="10"/></joint></robot>"#;
    let robot = Robot::from_urdf_str(urdf, "wheel.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap();
    let yaml = "wheel:\n  c:\n    type: effort_controllers/JointPositionController\n    joint: spin\n    pid: {p: 10.0, d: 2.0}\n";
    let mut cm = ControllerManager::new(&robot, &ControllerConfig::from_str(yaml, "w.yaml").unwrap(), g()).unwrap();
    let mut sim = Sim::with_positions(&robot, SimConfig { ground: false, ..SimConfig::default() }, &[3.0]).unwrap();
    // From 3.0 rad to -3.0 rad: the short way is +0.28 rad through π, not -6 rad.
    cm.set_command("c", -3.0).unwrap();
    let first = cm.update(&state(&sim)).unwrap();
    cm.update(&state(&sim)).unwrap();
    assert!(first.efforts[0] == 0.0);
    let out = cm.update(&JointState { stamp: 0.002, ..state(&sim) }).unwrap();
    assert!(out.efforts[0] > 0.0, "turned the long way: {:?}", out.efforts);
    let s = run(&mut sim, &mut cm, 4.0);
    let wrapped = (s.position[0] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    assert!((wrapped + 3.0).abs() < 1e-2 && s.position[0] > 3.0, "ended at {} ({wrapped})", s.position[0]);
}

#[test]
fn a_joint_not_in_the_urdf_is_named_with_its_controller_and_line() {
    let robot = Robot::builtin("arm_model").unwrap();
    let yaml = DEMO.replace("joint: 01_to_02", "joint: 01_to_03");
    let e = ControllerManager::new(&robot, &ControllerConfig::from_str(&yaml, "demo.yaml").unwrap(), g()).err().unwrap().to_string();
    // The line of the `joint:` key, the one to fix.
    assert!(
        e.contains("demo.yaml:23: controller `joint3_position_controller`: joint `01_to_03` is not a movable joint of robot `arm_model`"),
        "{e}"
    );
}

#[test]
fn controller_states_come_every_ten_updates_and_joint_states_at_the_publish_rate() {
    let (mut sim, mut cm) = arm(DEMO, &[0.0, 0.3, 0.6]);
    let (mut states, mut joint_states) = (0, 0);
    for _ in 0..1000 {
        let out = cm.update(&state(&sim)).unwrap();
        states += out.states.len();
        joint_states += out.joint_states.is_some() as usize;
        sim.set_all_efforts(&out.efforts).unwrap();
        sim.step();
    }
    assert_eq!(states, 3 * 100);
    assert_eq!(joint_states, 50, "50 Hz over 1 s");
}

#[test]
fn every_new_command_gets_a_step_response_report() {
    let (mut sim, mut cm) = arm(DEMO, &[0.0, 0.3, 0.6]);
    cm.update(&state(&sim)).unwrap();
    cm.set_command("joint2_position_controller", 0.6).unwrap();
    let mut reports = Vec::new();
    while sim.time() < 5.0 && reports.is_empty() {
        let out = cm.update(&state(&sim)).unwrap();
        reports.extend(out.step_responses);
        sim.set_all_efforts(&out.efforts).unwrap();
        sim.step();
    }
    let r = &reports[0];
    assert_eq!((r.controller.as_str(), r.joint.as_str()), ("joint2_position_controller", "00_to_01"));
    assert!(r.settled && (r.from - 0.3).abs() < 1e-6 && r.to == 0.6, "{r:?}");
    assert!(r.settling_time < 2.0 && r.rise_time > 0.0 && r.rise_time < r.settling_time, "{r:?}");
    assert!(r.steady_state_error.abs() <= r.band, "{r:?}");
    // A command replaced before it settles is reported as not settled.
    cm.set_command("joint2_position_controller", 0.2).unwrap();
    cm.set_command("joint2_position_controller", 0.4).unwrap();
    let out = cm.update(&state(&sim)).unwrap();
    assert_eq!(out.step_responses.len(), 1);
    assert!(!out.step_responses[0].settled);
}

#[test]
fn the_emergency_stop_holds_every_joint_where_it_is_and_refuses_commands_until_released() {
    let (mut sim, mut cm) = arm(DEMO, &[0.0, 0.3, 0.6]);
    cm.set_command("joint2_position_controller", 1.2).unwrap();
    let moving = run(&mut sim, &mut cm, 0.3);
    assert!(moving.position[1] > 0.35, "the shoulder should be on its way: {:?}", moving.position);
    cm.set_estop(true);
    let held_at = state(&sim).position;
    let s = run(&mut sim, &mut cm, 2.3);
    // It stops short of the goal, close to where it was when the stop came (it brakes).
    assert!(s.position[1] < 1.0, "the stop did not stop the shoulder: {:?}", s.position);
    assert!((s.position[1] - held_at[1]).abs() < 0.1, "held {:?}, now {:?}", held_at, s.position);
    assert!(s.velocity.iter().all(|v| v.abs() < 1e-3), "still moving: {:?}", s.velocity);
    let err = cm.set_command("joint2_position_controller", 0.0).unwrap_err().to_string();
    assert!(err.contains("emergency stop is on"), "{err}");
    cm.set_estop(false);
    cm.set_command("joint2_position_controller", 0.0).unwrap();
    let s = run(&mut sim, &mut cm, 5.0);
    assert!(s.position[1].abs() < 2e-3, "{:?}", s.position);
}

const TRAJECTORY: &str = "arm_model:
  joint_state_controller:
    type: joint_state_controller/JointStateController
    publish_rate: 50
  arm_controller:
    type: effort_controllers/JointTrajectoryController
    joints: [base_to_00, 00_to_01, 01_to_02]
    gravity_compensation: true
    gains:
      base_to_00: {p: 3000.0, i: 0.0, d: 700.0}
      00_to_01: {p: 3000.0, i: 0.0, d: 700.0}
      01_to_02: {p: 3000.0, i: 0.0, d: 700.0}
    constraints:
      goal_time: 2.0
      stopped_velocity_tolerance: 0.01
      base_to_00: {trajectory: 0.1, goal: 0.002}
      00_to_01: {trajectory: 0.1, goal: 0.002}
      01_to_02: {trajectory: 0.1, goal: 0.002}
";

fn point(positions: &[f64], velocities: &[f64], t: f64) -> braco_msgs::JointTrajectoryPoint {
    braco_msgs::JointTrajectoryPoint {
        positions: positions.to_vec(),
        velocities: velocities.to_vec(),
        time_from_start: t,
        ..Default::default()
    }
}

/// Runs until a trajectory result comes (or `seconds`); the results and the largest error to
/// the reference spline seen on the way.
fn follow(sim: &mut Sim, cm: &mut ControllerManager, seconds: f64) -> Vec<braco_msgs::MotionResult> {
    let mut results = Vec::new();
    while sim.time() < seconds && results.is_empty() {
        let out = cm.update(&state(sim)).unwrap();
        results.extend(out.results.into_iter().map(|(_, r)| r));
        sim.set_all_efforts(&out.efforts).unwrap();
        sim.step();
    }
    results
}

#[test]
fn a_trajectory_controller_follows_a_cubic_trajectory_through_its_points_and_reports_success() {
    let (mut sim, mut cm) = arm(TRAJECTORY, &[0.0, 0.3, 0.6]);
    run(&mut sim, &mut cm, 0.1);
    let t = braco_msgs::JointTrajectory {
        stamp: 0.0,
        // Any order: the controller maps the names.
        joint_names: vec!["01_to_02".into(), "base_to_00".into(), "00_to_01".into()],
        points: vec![point(&[0.8, 0.4, 0.6], &[0.2, 0.3, 0.2], 1.5), point(&[0.2, 0.8, 0.9], &[0.0, 0.0, 0.0], 3.0)],
    };
    cm.set_trajectory("arm_controller", t).unwrap();
    // Half way to the first point the shoulder is between its start and the point.
    let early = follow(&mut sim, &mut cm, 0.1 + 0.75);
    assert!(early.is_empty(), "{early:?}");
    let mid = state(&sim);
    assert!(mid.position[1] > 0.32 && mid.position[1] < 0.6, "{:?}", mid.position);
    let results = follow(&mut sim, &mut cm, 8.0);
    assert_eq!(results.len(), 1, "{results:?}");
    let r = &results[0];
    assert_eq!(r.status, braco_msgs::MotionStatus::Succeeded, "{}", r.message);
    // Reached after the last point's time (3 s after it started at 0.1 s), within goal_time.
    assert!(r.stamp >= 3.1 && r.stamp < 5.1, "{}", r.stamp);
    for (q, goal) in state(&sim).position.iter().zip([0.8, 0.9, 0.2]) {
        assert!((q - goal).abs() < 2e-3, "{:?}", state(&sim).position);
    }
}

#[test]
fn a_trajectory_the_arm_cannot_follow_is_aborted_by_its_path_tolerance() {
    let (mut sim, mut cm) = arm(TRAJECTORY, &[0.0, 0.3, 0.6]);
    run(&mut sim, &mut cm, 0.1);
    // Half a turn of the base in 50 ms: far beyond what 3000 N·m/rad can follow.
    let t = braco_msgs::JointTrajectory {
        stamp: 0.0,
        joint_names: vec!["base_to_00".into(), "00_to_01".into(), "01_to_02".into()],
        points: vec![point(&[3.0, 0.3, 0.6], &[], 0.05)],
    };
    cm.set_trajectory("arm_controller", t).unwrap();
    let results = follow(&mut sim, &mut cm, 3.0);
    assert_eq!(results[0].status, braco_msgs::MotionStatus::Aborted, "{:?}", results);
    assert!(results[0].message.contains("`base_to_00`") && results[0].message.contains("trajectory tolerance"), "{}", results[0].message);
}

#[test]
fn a_bad_trajectory_is_refused_with_the_reason() {
    let (_, mut cm) = arm(TRAJECTORY, &[0.0, 0.3, 0.6]);
    let missing = braco_msgs::JointTrajectory { stamp: 0.0, joint_names: vec!["base_to_00".into()], points: vec![point(&[0.1], &[], 1.0)] };
    assert!(cm.set_trajectory("arm_controller", missing).unwrap_err().to_string().contains("joint `00_to_01` is missing"));
    let wrong = braco_msgs::JointTrajectory { stamp: 0.0, joint_names: vec!["elbow".into()], points: vec![] };
    assert!(cm.set_trajectory("arm_controller", wrong).unwrap_err().to_string().contains("joint `elbow` is not one of its joints"));
    let bad_yaml = TRAJECTORY.replace("      01_to_02: {p: 3000.0, i: 0.0, d: 700.0}\n", "");
    let e = ControllerConfig::from_str(&bad_yaml, "t.yaml").unwrap_err().to_string();
    assert!(e.contains("t.yaml:5: controller `arm_controller`: no gains for joint `01_to_02`"), "{e}");
}

/// A 0.2 rad step of every joint at once, from `q0`, for a built-in arm and its controller
/// file; the time every joint is within 1 mrad for good.
fn step_every_joint(robot: &str, yaml: &str, q0: &[f64]) -> (Option<f64>, Vec<f64>, Vec<f64>) {
    let robot = Robot::builtin(robot).unwrap();
    let mut cm = ControllerManager::new(&robot, &ControllerConfig::from_str(yaml, "test.yaml").unwrap(), g()).unwrap();
    let q0 = q0.to_vec();
    let mut sim = Sim::with_positions(&robot, SimConfig::default(), &q0).unwrap();
    let targets: Vec<f64> = q0.iter().map(|q| q + 0.2).collect();
    for (k, t) in targets.iter().enumerate() {
        cm.set_command(&format!("joint{}_position_controller", k + 1), *t).unwrap();
    }
    let mut settled = None;
    while sim.time() < 5.0 {
        let s = state(&sim);
        let within = s.position.iter().zip(&targets).all(|(q, t)| (q - t).abs() < 1e-3);
        match (within, settled) {
            (true, None) => settled = Some(s.stamp),
            (false, Some(_)) => settled = None,
            _ => {}
        }
        let out = cm.update(&s).unwrap();
        sim.set_all_efforts(&out.efforts).unwrap();
        sim.step();
    }
    (settled, state(&sim).position, targets)
}

#[test]
fn every_joint_of_the_ur5_settles_a_step_within_a_milliradian_in_a_second() {
    // The UR5's home pose, upright: at all zeros the arm lies along the ground.
    let home = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
    let (t, q, targets) = step_every_joint("ur5", include_str!("../../../config/ur5_control.yaml"), &home);
    eprintln!("ur5 settled at {t:?} s");
    assert!(t.is_some_and(|t| t < 1.0), "ur5: settled at {t:?}; final {q:?}, targets {targets:?}");
}

#[test]
fn every_joint_of_the_panda_settles_a_step_within_a_milliradian_in_a_second() {
    let robot = Robot::builtin("panda").unwrap();
    let mid = braco_kinematics::Chain::new(&robot, None).unwrap().mid_limits();
    let (t, q, targets) = step_every_joint("panda", include_str!("../../../config/panda_control.yaml"), &mid);
    eprintln!("panda settled at {t:?} s");
    assert!(t.is_some_and(|t| t < 1.0), "panda: settled at {t:?}; final {q:?}, targets {targets:?}");
}

const POSITION_INTERFACE: &str = "arm_model:
  joint1_position_controller:
    type: position_controllers/JointPositionController
    joint: base_to_00
  joint2_position_controller:
    type: position_controllers/JointPositionController
    joint: 00_to_01
  joint3_position_controller:
    type: position_controllers/JointPositionController
    joint: 01_to_02
";

/// Runs the closed loop with the position interface: the manager's positions go to the
/// simulator's drive servos.
fn run_positions(sim: &mut Sim, cm: &mut ControllerManager, seconds: f64) -> JointState {
    while sim.time() < seconds - 1e-12 {
        let out = cm.update(&state(sim)).unwrap();
        let names = sim.joint_names();
        let (n, p): (Vec<String>, Vec<f64>) = out.positions.iter().map(|(j, v)| (names[*j].clone(), *v)).unzip();
        sim.set_positions(&n, &p).unwrap();
        sim.set_all_efforts(&out.efforts).unwrap();
        sim.step();
    }
    state(sim)
}

#[test]
fn position_controllers_hold_the_arm_and_move_it_through_the_position_interface() {
    let (mut sim, mut cm) = arm(POSITION_INTERFACE, &[0.0, 0.3, 0.6]);
    // Without a command each joint holds where it started, against gravity.
    let s = run_positions(&mut sim, &mut cm, 1.0);
    for (q, start) in s.position.iter().zip([0.0, 0.3, 0.6]) {
        assert!((q - start).abs() < 1e-3, "{:?}", s.position);
    }
    for (k, t) in [0.4, 0.6, 0.2].iter().enumerate() {
        cm.set_command(&format!("joint{}_position_controller", k + 1), *t).unwrap();
    }
    let s = run_positions(&mut sim, &mut cm, 3.0);
    for (q, t) in s.position.iter().zip([0.4, 0.6, 0.2]) {
        assert!((q - t).abs() < 1e-3, "{:?}", s.position);
    }
    assert!(s.velocity.iter().all(|v| v.abs() < 1e-3), "{:?}", s.velocity);
}

/// One closed-loop step through both interfaces: the positions to the simulator's drive
/// servos, the efforts to the rest; the results that came.
fn step_both(sim: &mut Sim, cm: &mut ControllerManager) -> Vec<braco_msgs::MotionResult> {
    let out = cm.update(&state(sim)).unwrap();
    if !out.positions.is_empty() {
        let all = sim.joint_names();
        let names: Vec<String> = out.positions.iter().map(|(j, _)| all[*j].clone()).collect();
        let values: Vec<f64> = out.positions.iter().map(|(_, v)| *v).collect();
        sim.set_positions(&names, &values).unwrap();
    }
    sim.set_all_efforts(&out.efforts).unwrap();
    sim.step();
    out.results.into_iter().map(|(_, r)| r).collect()
}

const ROS2_TRAJECTORY: &str = "controller_manager:
  ros__parameters:
    update_rate: 1000
    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster
    arm_controller:
      type: joint_trajectory_controller/JointTrajectoryController
arm_controller:
  ros__parameters:
    joints: [base_to_00, 00_to_01, 01_to_02]
    command_interfaces: [position]
    state_interfaces: [position, velocity]
";

#[test]
fn a_ros2_trajectory_controller_on_the_position_interface_takes_the_arm_to_its_goal() {
    let (mut sim, mut cm) = arm(ROS2_TRAJECTORY, &[0.0, 0.3, 0.6]);
    assert!(cm.uses_position_interface());
    let t = braco_msgs::JointTrajectory {
        stamp: 0.0,
        joint_names: vec!["base_to_00".into(), "00_to_01".into(), "01_to_02".into()],
        points: vec![point(&[0.5, 0.6, 0.3], &[0.0, 0.0, 0.0], 2.0)],
    };
    cm.set_trajectory("arm_controller", t).unwrap();
    let mut results = Vec::new();
    while sim.time() < 6.0 && results.is_empty() {
        results = step_both(&mut sim, &mut cm);
    }
    let [r] = results.as_slice() else { panic!("{results:?}") };
    assert_eq!(r.status, braco_msgs::MotionStatus::Succeeded, "{r:?}");
    assert!(sim.time() > 2.0, "not before the last point's time: {}", sim.time());
    for (q, goal) in sim.positions().iter().zip([0.5, 0.6, 0.3]) {
        assert!((q - goal).abs() < 2e-3, "{:?}", sim.positions());
    }
}

#[test]
fn the_example_gripper_closes_on_command_and_reports_where_it_stopped() {
    let pkg = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/descriptions/gripper_arm");
    let robot = Robot::from_file(&pkg.join("urdf/gripper_arm.urdf.xacro"), &SearchPath::default()).unwrap();
    let config = ControllerConfig::from_file(&pkg.join("config/controllers.yaml")).unwrap();
    let mut cm = ControllerManager::new(&robot, &config, g()).unwrap();
    assert_eq!(cm.grippers(), ["gripper_controller"]);
    let mut sim = Sim::with_positions(&robot, SimConfig::default(), &[0.0, 0.3, 0.6, 0.0]).unwrap();
    for target in [0.02, 0.0] {
        cm.set_command("gripper_controller", target).unwrap();
        let mut results = Vec::new();
        while results.is_empty() && sim.time() < 10.0 {
            results = step_both(&mut sim, &mut cm);
        }
        let [r] = results.as_slice() else { panic!("no gripper result by {} s", sim.time()) };
        assert_eq!(r.status, braco_msgs::MotionStatus::Succeeded, "{r:?}");
        assert_eq!(r.name, ["finger_left_joint"]);
        assert!((r.measured[0] - target).abs() <= 0.001, "{r:?}");
    }
    // The arm's group controller held it where it started meanwhile.
    for (q, start) in sim.positions().iter().zip([0.0, 0.3, 0.6]) {
        assert!((q - start).abs() < 2e-3, "{:?}", sim.positions());
    }
}

#[test]
fn a_joint_state_of_another_robot_is_refused_naming_the_joints_and_nothing_is_computed() {
    let (sim, mut cm) = arm(DEMO, &[0.0, 0.3, 0.6]);
    let other = JointState { stamp: 0.001, name: vec!["elbow".into()], position: vec![0.2], velocity: vec![0.0], effort: vec![] };
    let e = cm.update(&other).unwrap_err().to_string();
    assert!(e.contains("1 positions for 3 joints") && e.contains("base_to_00, 00_to_01, 01_to_02"), "{e}");
    // The refused state left no trace: the next good one is the first update.
    let out = cm.update(&state(&sim)).unwrap();
    assert_eq!(out.efforts.len(), 3);
}
