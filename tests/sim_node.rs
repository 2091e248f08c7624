//! The simulator node over real Zenoh: lockstep is repeatable bit for bit, the services
//! reset, pause and step it, and bad efforts are reported while it goes on.

mod common;

use std::{sync::Arc, time::Duration};

use braco_msgs::{services, topics, Bool, Clock, JointEfforts, JointGoal, UInt64};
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
    let step = user.client(&services::SIM_STEP).unwrap();
    let c: Clock = within(10.0, "sim/step", step.call(&UInt64 { data: 10 }, Duration::from_secs(5))).await.unwrap();
    assert_eq!(c.step, 10);
    assert!((c.clock - 0.01).abs() < 1e-12);

    let reset = user.client(&services::SIM_RESET).unwrap();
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
    let pause = user.client(&services::SIM_PAUSE).unwrap();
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
    assert!(efforts.wait_for_subscriber(Duration::from_secs(30)).await, "the simulator's effort subscription did not come");
    for (name, value) in [("elbow", 1.0), ("base_to_00", f64::NAN)] {
        efforts.put(&JointEfforts { name: vec![name.into()], effort: vec![value], ..Default::default() }).await.unwrap();
    }
    let a = within(10.0, "the first report", rosout.recv()).await.unwrap();
    let b = within(10.0, "the second report", rosout.recv()).await.unwrap();
    assert!(a.msg.contains("no joint `elbow`") && a.key == "arm_model/hardware/effort", "{a:?}");
    assert!(b.msg.contains("not a finite number"), "{b:?}");
    let before = within(10.0, "the clock", clock.recv()).await.unwrap().step;
    within(30.0, "the clock to go on after the bad efforts", async { while clock.recv().await.unwrap().step <= before + 100 {} }).await;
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
    // Every state, to see what the last effort does once the controller has gone.
    let mut every = user.subscriber(&topics::HARDWARE_STATE, Queue::Fifo(1 << 16)).await.unwrap();
    let efforts = user.publisher(&topics::HARDWARE_EFFORT).await.unwrap();
    let names: Vec<String> = ["base_to_00", "00_to_01", "01_to_02"].map(String::from).to_vec();
    // A controller spinning the base up (an open-loop 600 N·m on the yaw), answering every
    // state, until it dies mid-motion with the arm turning.
    let mut last = None;
    within(60.0, "the base turning at 0.2 rad/s", async {
        loop {
            let s = states.recv().await.unwrap();
            if s.velocity[0] > 0.2 {
                break;
            }
            efforts.put(&JointEfforts { stamp: s.stamp, step: 0, name: names.clone(), effort: vec![600.0, 0.0, 0.0] }).await.unwrap();
            last = Some((s.stamp, s.velocity[0]));
        }
    })
    .await;
    let braking = within(30.0, "the brake's report on rosout", brake_log(&mut rosout)).await;
    assert!(braking.msg.contains("braking, every joint held where it is"), "{braking:?}");
    // Held: half a second of simulated time later the base has stopped where it was braked.
    let at = within(10.0, "a state", states.recv()).await.unwrap();
    // The last effort drove the arm only for the steps the simulator may run ahead of its
    // controllers (2 ms), not for the whole timeout (0.1 s): the base slows down (braked)
    // within a few steps of the last state answered.
    let (t1, v1) = last.unwrap();
    let mut fastest = v1;
    let braked_at = within(30.0, "the base slowing down, in every state", async {
        loop {
            let s = every.recv().await.unwrap();
            if s.stamp > t1 {
                fastest = fastest.max(s.velocity[0]);
                if s.velocity[0] < fastest - 0.05 {
                    return s.stamp;
                }
            }
        }
    })
    .await;
    assert!(
        braked_at - t1 < 0.02,
        "the last effort drove the base for {:.3} s after its controller stopped ({v1:.3} → {fastest:.3} rad/s)",
        braked_at - t1
    );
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

/// Runs a controller that answers 5 ms after each state it takes (the newest), naming the
/// state it answers; returns how far past that state the simulator had gone by the next answer,
/// at most (s), and the simulator's reports on `rosout`. Measured from the third answer after
/// the first one that names a state (stamp > 0; the first state's stamp is 0, which names
/// none): until then the simulator has no controller to wait for and runs ahead, and the
/// states it published meanwhile still reach the controller for an answer or two.
async fn late_controller(ns: &str, max_control_delay: f64) -> (f64, Vec<braco_msgs::Log>) {
    let session = listening_session(free_port()).await;
    // A second before the brake: a busy machine that stalls the controller for longer than the
    // default 50 ms would let the simulator run on by design (the controllers look gone),
    // which is not what this measures.
    let config =
        SimNodeConfig { mode: Mode::Realtime, initial: vec![0.0, 0.3, 0.6], max_control_delay, command_timeout: 1.0, ..Default::default() };
    let user = node(&session, ns, "controller").await;
    let mut rosout = user.subscriber(&topics::ROSOUT, Queue::Fifo(64)).await.unwrap();
    let mut states = user.subscriber(&topics::HARDWARE_STATE, Queue::KeepLast(1)).await.unwrap();
    let efforts = user.publisher(&topics::HARDWARE_EFFORT).await.unwrap();
    let sim = start(&session, ns, config).await;
    let names: Vec<String> = ["base_to_00", "00_to_01", "01_to_02"].map(String::from).to_vec();
    let mut lead: f64 = 0.0;
    let mut logs = Vec::new();
    within(60.0, "60 late answers", async {
        let mut answered = None;
        let mut stamped = 0;
        for _ in 0..60 {
            let s = states.recv().await.unwrap();
            if let Some(a) = answered.filter(|_| stamped >= 3) {
                lead = lead.max(s.stamp - a);
            }
            stamped += usize::from(s.stamp > 0.0);
            tokio::time::sleep(Duration::from_millis(5)).await;
            efforts.put(&JointEfforts { stamp: s.stamp, step: 0, name: names.clone(), effort: vec![0.0; 3] }).await.unwrap();
            answered = Some(s.stamp);
        }
    })
    .await;
    while let Ok(Some(log)) = rosout.try_recv().await {
        logs.push(log);
    }
    sim.abort();
    (lead, logs)
}

#[tokio::test(flavor = "multi_thread")]
async fn a_realtime_simulator_waits_for_a_controller_that_answers_late_instead_of_running_ahead() {
    let (lead, logs) = late_controller("paced/arm_model", 0.002).await;
    assert!(lead <= 0.002 + 1e-9, "the simulator ran {:.1} ms past the state answered (max_control_delay 2 ms)", lead * 1e3);
    // 60 answers 5 ms apart, 2 ms of simulation each: 0.18 s behind the wall clock, and said.
    let slow = logs.iter().find(|l| l.key == "real_time").unwrap_or_else(|| panic!("no real_time report on rosout: {logs:?}"));
    assert!(slow.msg.contains("behind the wall clock") && slow.msg.contains("waited for the controllers"), "{slow:?}");
    // The same controller with no limit: the simulator runs on by the wall clock, 5 ms and more
    // past each answer (what let a busy machine put the controllers a second behind the arm).
    let (lead, logs) = late_controller("unpaced/arm_model", 0.0).await;
    assert!(lead > 0.004, "without a limit the simulator still kept within {:.1} ms", lead * 1e3);
    assert!(!logs.iter().any(|l| l.key == "real_time"), "{logs:?}");
}
