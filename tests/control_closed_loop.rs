//! Controllers and simulator in closed loop over real Zenoh, in lockstep: the built-in
//! controller files settle every joint of every built-in arm, and the paper's own gains sag
//! under gravity.

mod common;

use std::{sync::Arc, time::Duration};

use braco_control::config::ControllerConfig;
use braco_msgs::{topics, Float64, JointState};
use braco_robot::Robot;
use braco_runtime::Queue;
use braco_sim::node::{Mode, SimNodeConfig};
use common::*;

/// Runs sim + controllers in lockstep from `initial`, commands `targets`, and returns the
/// hardware states of the first `seconds` of simulated time.
async fn run(ns: &str, yaml: &str, initial: [f64; 3], targets: [f64; 3], seconds: f64) -> Vec<JointState> {
    run_arm("arm_model", ns, yaml, &initial, &targets, seconds).await
}

/// The controller manager of `ns`, under standard gravity.
async fn controller_manager(
    session: &zenoh::Session,
    ns: &str,
    robot: Arc<Robot>,
    config: ControllerConfig,
) -> tokio::task::JoinHandle<()> {
    braco_control::node::spawn(node(session, ns, "controller_manager").await, robot, config, [0.0, 0.0, -braco_sim::STANDARD_GRAVITY])
        .await
        .unwrap()
}

/// [`run`] for any built-in arm: one position controller per joint, `joint<k>_position_controller`.
async fn run_arm(robot: &str, ns: &str, yaml: &str, initial: &[f64], targets: &[f64], seconds: f64) -> Vec<JointState> {
    let session = listening_session(free_port()).await;
    let robot = Arc::new(Robot::builtin(robot).unwrap());
    let config = ControllerConfig::from_str(yaml, "test.yaml").unwrap();
    let user = node(&session, ns, "user").await;
    let mut states = user.subscriber(&topics::HARDWARE_STATE, Queue::Fifo(100_000)).await.unwrap();
    let cm = controller_manager(&session, ns, robot.clone(), config).await;
    let mut commands = Vec::new();
    for k in 1..=targets.len() {
        commands.push(user.publisher(&topics::controller_command(&format!("joint{k}_position_controller")).unwrap()).await.unwrap());
    }
    // Commands go out once the controllers subscribe and before the simulator starts: the
    // controller manager takes them at its first state, or within a few steps (its command
    // tasks forward them), which shifts a settle time by milliseconds at most.
    for (p, t) in commands.iter().zip(targets) {
        assert!(p.wait_for_subscriber(Duration::from_secs(30)).await, "no controller subscribed to a command within 30 s");
        p.put(&Float64 { data: *t }).await.unwrap();
    }
    let sim_config = SimNodeConfig { mode: Mode::Lockstep, initial: initial.to_vec(), ..Default::default() };
    let sim = braco_sim::node::spawn(node(&session, ns, "sim").await, robot, sim_config).await.unwrap();
    let mut out = Vec::new();
    within(120.0, "the closed loop", async {
        loop {
            let s = states.recv().await.unwrap();
            let done = s.stamp >= seconds;
            out.push(s);
            if done {
                break;
            }
        }
    })
    .await;
    sim.abort();
    cm.abort();
    out
}

fn settle_time(states: &[JointState], targets: &[f64], tol: f64) -> Option<f64> {
    let last_out = states.iter().rposition(|s| s.position.iter().zip(targets).any(|(q, t)| (q - t).abs() > tol))?;
    states.get(last_out + 1).map(|s| s.stamp)
}

#[tokio::test(flavor = "multi_thread")]
async fn the_demo_gains_settle_every_joint_within_a_milliradian_in_two_seconds() {
    let yaml = include_str!("../config/demo_control.yaml");
    let targets = [0.4, 0.6, 0.2];
    let states = run("demo/arm_model", yaml, [0.0, 0.3, 0.6], targets, 3.0).await;
    let last = states.last().unwrap();
    let t = settle_time(&states, &targets, 1e-3);
    eprintln!("settled at {t:?} s; final {:?}", last.position);
    assert!(t.is_some_and(|t| t < 2.0), "did not settle within 1 mrad in 2 s: {t:?}, final {:?}", last.position);
}

#[tokio::test(flavor = "multi_thread")]
async fn every_joint_of_the_ur5_and_the_panda_settles_a_step_in_lockstep_over_zenoh() {
    // The UR5 from its upright home pose (at all zeros it lies along the ground), the Panda
    // from the middle of its limits; every joint steps 0.2 rad at once.
    let ur5_home = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
    let panda = Robot::builtin("panda").unwrap();
    let panda_mid = braco_kinematics::Chain::new(&panda, None).unwrap().mid_limits();
    for (robot, yaml, q0) in [
        ("ur5", include_str!("../config/ur5_control.yaml"), ur5_home.to_vec()),
        ("panda", include_str!("../config/panda_control.yaml"), panda_mid),
    ] {
        let targets: Vec<f64> = q0.iter().map(|q| q + 0.2).collect();
        let states = run_arm(robot, &format!("steps/{robot}"), yaml, &q0, &targets, 1.5).await;
        let t = settle_time(&states, &targets, 1e-3);
        eprintln!("{robot}: settled within 1 mrad at {t:?} s");
        assert!(
            t.is_some_and(|t| t < 1.0),
            "{robot}: did not settle within 1 mrad in 1 s: {t:?}, final {:?}",
            states.last().map(|s| &s.position)
        );
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn the_papers_gains_sag_under_gravity() {
    let yaml = include_str!("../config/arm_model_control.yaml");
    let targets = [0.0, 0.6, 0.2];
    let states = run("paper/arm_model", yaml, [0.0, 0.6, 0.2], targets, 3.0).await;
    let last = states.last().unwrap();
    let sag = (last.position[1] - targets[1]).abs();
    eprintln!("paper gains: final {:?}, shoulder error {sag} rad", last.position);
    // p = 100 N·m/rad cannot hold the arm (hundreds of N·m of gravity load): it falls far.
    assert!(sag > 0.1, "the paper's gains held the shoulder within {sag} rad");
}

#[tokio::test(flavor = "multi_thread")]
async fn gains_change_live_and_a_nan_command_is_reported() {
    let port = free_port();
    let session = listening_session(port).await;
    let ns = "live/arm_model";
    let robot = Arc::new(Robot::builtin("arm_model").unwrap());
    let config = ControllerConfig::from_str(include_str!("../config/demo_control.yaml"), "demo_control.yaml").unwrap();
    let user = node(&session, ns, "user").await;
    let mut rosout = user.subscriber(&topics::ROSOUT, Queue::Fifo(64)).await.unwrap();
    let mut state = user.subscriber(&topics::controller_state("joint2_position_controller").unwrap(), Queue::KeepLast(1)).await.unwrap();
    let cm = controller_manager(&session, ns, robot.clone(), config).await;
    let sim = braco_sim::node::spawn(
        node(&session, ns, "sim").await,
        robot,
        SimNodeConfig { initial: vec![0.0, 0.3, 0.6], ..Default::default() },
    )
    .await
    .unwrap();
    let s = within(10.0, "a controller state", state.recv()).await.unwrap();
    assert_eq!((s.p, s.d, s.joint.as_str()), (3000.0, 700.0, "00_to_01"));

    let out = tokio::task::spawn_blocking(move || {
        run_with_timeout(
            braco(port, &["param", "set", "live/arm_model/controller_manager", "joint2_position_controller/pid/p", "1500"]),
            Duration::from_secs(20),
        )
    })
    .await
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    within(10.0, "the new gain in the controller state", async { while state.recv().await.unwrap().p != 1500.0 {} }).await;

    let cmd = user.publisher(&topics::controller_command("joint2_position_controller").unwrap()).await.unwrap();
    cmd.put(&Float64 { data: f64::NAN }).await.unwrap();
    let log = within(10.0, "the report", rosout.recv()).await.unwrap();
    assert!(log.msg.contains("not a finite number") && log.key.ends_with("joint2_position_controller/command"), "{log:?}");
    // Still holding where it was.
    let s = within(10.0, "a controller state", state.recv()).await.unwrap();
    assert!((s.process_value - 0.3).abs() < 0.01, "{s:?}");
    sim.abort();
    cm.abort();
}

#[tokio::test(flavor = "multi_thread")]
async fn position_controllers_move_the_arm_through_the_simulators_position_interface_in_lockstep() {
    let yaml = "arm_model:
  joint1_position_controller: {type: position_controllers/JointPositionController, joint: base_to_00}
  joint2_position_controller: {type: position_controllers/JointPositionController, joint: 00_to_01}
  joint3_position_controller: {type: position_controllers/JointPositionController, joint: 01_to_02}
";
    let targets = [0.4, 0.6, 0.2];
    let states = run("position/arm_model", yaml, [0.0, 0.3, 0.6], targets, 2.0).await;
    let t = settle_time(&states, &targets, 1e-3);
    eprintln!("position interface: settled at {t:?} s");
    assert!(t.is_some_and(|t| t < 1.0), "did not settle within 1 mrad in 1 s: {t:?}, final {:?}", states.last().map(|s| &s.position));
}
