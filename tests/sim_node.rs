//! The simulator node over real Zenoh: lockstep is repeatable bit for bit, the services
//! reset, pause and step it, and bad efforts are reported while it goes on.

mod common;

use std::{sync::Arc, time::Duration};

use braco_msgs::{topics, Bool, Clock, JointEfforts, JointGoal, UInt64};
use braco_robot::Robot;
use braco_runtime::Queue;
use braco_sim::node::{self, Mode, SimNodeConfig};
use common::*;

async fn start(session: &zenoh::Session, ns: &str, config: SimNodeConfig) -> tokio::task::JoinHandle<()> {
    let n = node(session, ns, "sim").await;
    node::spawn(n, Arc::new(Robot::builtin("arm_model").unwrap()), config).await.unwrap()
}

async fn lockstep_run(ns: &str) -> Vec<Vec<f64>> {
    let session = listening_session(free_port()).await;
    let config = SimNodeConfig { mode: Mode::Lockstep, initial: vec![0.0, 0.3, 0.6], ..Default::default() };
    let controller = node(&session, ns, "controller").await;
    let mut clock = controller.subscriber(&topics::CLOCK, Queue::Fifo(4096)).await.unwrap();
    let mut states = controller.subscriber(&topics::HARDWARE_STATE, Queue::Fifo(4096)).await.unwrap();
    let efforts = controller.publisher(&topics::HARDWARE_EFFORT).await.unwrap();
    let sim = start(&session, ns, config).await;
    let names: Vec<String> = ["base_to_00", "00_to_01", "01_to_02"].map(String::from).to_vec();
    let mut trajectory = Vec::new();
    within(60.0, "500 lockstep steps", async {
        loop {
            let c = clock.recv().await.unwrap();
            let s = states.recv().await.unwrap();
            trajectory.push(s.position.clone());
            if c.step == 500 {
                break;
            }
            // An open-loop effort that depends only on the step: the run must repeat exactly.
            let k = c.step as f64;
            let msg =
                JointEfforts { stamp: c.clock, step: c.step, name: names.clone(), effort: vec![50.0 * (k * 0.01).sin(), 200.0, -80.0] };
            efforts.put(&msg).await.unwrap();
        }
    })
    .await;
    sim.abort();
    trajectory
}

#[tokio::test(flavor = "multi_thread")]
async fn lockstep_runs_with_the_same_inputs_are_bit_identical() {
    let a = lockstep_run("run_a/arm_model").await;
    let b = lockstep_run("run_b/arm_model").await;
    assert_eq!(a.len(), 501);
    assert_eq!(a, b, "two lockstep runs differ");
    assert!(a[500] != a[0], "the arm did not move");
}

#[tokio::test(flavor = "multi_thread")]
async fn reset_pause_and_step_services_drive_the_clock() {
    let port = free_port();
    let session = listening_session(port).await;
    let sim = start(&session, "arm_model", SimNodeConfig { mode: Mode::Fast, paused: true, ..Default::default() }).await;
    let user = node(&session, "arm_model", "user").await;
    let step = user.client(&node::STEP).unwrap();
    let c: Clock = within(10.0, "sim/step", step.call(&UInt64 { data: 10 }, Duration::from_secs(5))).await.unwrap();
    assert_eq!(c.step, 10);
    assert!((c.clock - 0.01).abs() < 1e-12);

    let reset = user.client(&node::RESET).unwrap();
    let mut states = user.subscriber(&topics::HARDWARE_STATE, Queue::KeepLast(1)).await.unwrap();
    let c = reset.call(&JointGoal { position: vec![0.1, 0.2, 0.3], ..Default::default() }, Duration::from_secs(5)).await.unwrap();
    assert_eq!(c.step, 0);
    let s = within(10.0, "the state after reset", states.recv()).await.unwrap();
    assert!(s.position.iter().zip([0.1, 0.2, 0.3]).all(|(a, b)| (a - b).abs() < 1e-9), "{:?}", s.position);
    let bad = reset
        .call(&JointGoal { name: vec!["elbow".into()], position: vec![0.1], ..Default::default() }, Duration::from_secs(5))
        .await
        .unwrap_err();
    assert!(bad.to_string().contains("joint_states order"), "{bad}");

    // From the command line, as a student would: unpause, and time runs.
    let out = tokio::task::spawn_blocking(move || {
        run_with_timeout(braco(port, &["service", "call", "arm_model/sim/pause", r#"{"data": false}"#]), Duration::from_secs(20))
    })
    .await
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let mut clock = user.subscriber(&topics::CLOCK, Queue::KeepLast(1)).await.unwrap();
    let later = within(10.0, "the clock to run", async {
        loop {
            let c = clock.recv().await.unwrap();
            if c.step > 100 {
                return c;
            }
        }
    })
    .await;
    assert!(later.clock > 0.1);
    let pause = user.client(&node::PAUSE).unwrap();
    pause.call(&Bool { data: true }, Duration::from_secs(5)).await.unwrap();
    sim.abort();
}

#[tokio::test(flavor = "multi_thread")]
async fn bad_efforts_are_reported_and_the_simulation_goes_on() {
    let session = listening_session(free_port()).await;
    let sim = start(&session, "arm_model", SimNodeConfig { mode: Mode::Fast, ..Default::default() }).await;
    let user = node(&session, "arm_model", "user").await;
    let mut rosout = user.subscriber(&topics::ROSOUT, Queue::Fifo(64)).await.unwrap();
    let efforts = user.publisher(&topics::HARDWARE_EFFORT).await.unwrap();
    let mut clock = user.subscriber(&topics::CLOCK, Queue::KeepLast(1)).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    for (name, value) in [("elbow", 1.0), ("base_to_00", f64::NAN)] {
        efforts.put(&JointEfforts { name: vec![name.into()], effort: vec![value], ..Default::default() }).await.unwrap();
    }
    let a = within(10.0, "the first report", rosout.recv()).await.unwrap();
    let b = within(10.0, "the second report", rosout.recv()).await.unwrap();
    assert!(a.msg.contains("no joint `elbow`") && a.key == "arm_model/hardware/effort", "{a:?}");
    assert!(b.msg.contains("not a finite number"), "{b:?}");
    let before = clock.recv().await.unwrap().step;
    tokio::time::sleep(Duration::from_millis(200)).await;
    let after = within(10.0, "the clock", clock.recv()).await.unwrap().step;
    assert!(after > before, "the simulation stopped");
    sim.abort();
}

/// The next `rosout` entry about the brake.
async fn brake_log(rosout: &mut braco_runtime::Subscriber<braco_msgs::Log>) -> braco_msgs::Log {
    loop {
        let log = rosout.recv().await.unwrap();
        if log.key == "brake" {
            return log;
        }
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_controller_that_stops_mid_motion_leaves_the_arm_braked_not_flung() {
    let session = listening_session(free_port()).await;
    let config = SimNodeConfig { mode: Mode::Realtime, initial: vec![0.0, 0.3, 0.6], command_timeout: 0.1, ..Default::default() };
    let sim = start(&session, "braked/arm_model", config).await;
    let user = node(&session, "braked/arm_model", "controller").await;
    let mut rosout = user.subscriber(&topics::ROSOUT, Queue::Fifo(64)).await.unwrap();
    let mut states = user.subscriber(&topics::HARDWARE_STATE, Queue::KeepLast(1)).await.unwrap();
    let efforts = user.publisher(&topics::HARDWARE_EFFORT).await.unwrap();
    let names: Vec<String> = ["base_to_00", "00_to_01", "01_to_02"].map(String::from).to_vec();
    // A controller spinning the base up (an open-loop 600 N·m on the yaw), answering every
    // state, until it dies mid-motion with the arm turning.
    within(60.0, "the base turning at 0.2 rad/s", async {
        loop {
            let s = states.recv().await.unwrap();
            if s.velocity[0] > 0.2 {
                break;
            }
            efforts.put(&JointEfforts { stamp: s.stamp, step: 0, name: names.clone(), effort: vec![600.0, 0.0, 0.0] }).await.unwrap();
        }
    })
    .await;
    let braking = within(30.0, "the brake's report on rosout", brake_log(&mut rosout)).await;
    assert!(braking.msg.contains("braking, every joint held where it is"), "{braking:?}");
    // Held: half a second of simulated time later the base has stopped where it was braked.
    let at = within(10.0, "a state", states.recv()).await.unwrap();
    let later = within(30.0, "half a second of simulated time", async {
        loop {
            let s = states.recv().await.unwrap();
            if s.stamp > at.stamp + 0.5 {
                return s;
            }
        }
    })
    .await;
    assert!(later.velocity[0].abs() < 0.02, "the base still turns at {} rad/s", later.velocity[0]);
    assert!((later.position[0] - at.position[0]).abs() < 0.05, "{} → {}", at.position[0], later.position[0]);
    // A command again releases it.
    efforts.put(&JointEfforts { stamp: later.stamp, step: 0, name: names.clone(), effort: vec![0.0, 0.0, 0.0] }).await.unwrap();
    let released = within(30.0, "the brake released", brake_log(&mut rosout)).await;
    assert!(released.msg.contains("released"), "{released:?}");
    sim.abort();
}
