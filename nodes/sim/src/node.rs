//! The simulator node: [`Sim`] over Zenoh, as `gazebo_ros_control` was for Gazebo.
//!
//! - subscribes `P/hardware/effort` ([`JointEfforts`]); bad names or values are reported
//!   on `rosout` and dropped, the simulation goes on;
//! - subscribes `P/hardware/position` (`JointPositions`, the position interface): each named
//!   joint is held there by its drive servo until the next reset (see [`Sim::set_positions`]);
//! - publishes `P/hardware/state` every step, `P/clock` every step, `P/tf` at `tf_rate`;
//! - services `P/sim/reset` ([`JointGoal`]: positions, or none for the initial ones),
//!   `P/sim/pause` ([`Bool`]), `P/sim/step` ([`UInt64`] steps; works while paused), each
//!   answering with the [`Clock`].
//!
//! - brakes when its commands stop: once efforts or positions have come, if none comes for
//!   `command_timeout` seconds (the controller manager crashed, or its machine left the
//!   network), every joint is held where it is by its drive servo, and `rosout` says so; the
//!   next command releases the brake. The last effort is never applied longer than that, so
//!   a controller that dies mid-motion does not fling the arm. The timeout counts both
//!   simulated and wall-clock time (a command is stale when it is older than the timeout in
//!   both): simulated time bounds what the stale effort does to the arm, wall-clock time
//!   keeps a process that was not scheduled for a moment (a busy machine) from braking when
//!   it resumes.
//!
//! Time modes ([`Mode`]): `realtime` (scaled by `real_time_factor`), `fast` (as fast as it
//! can), `lockstep` (a step happens only when efforts for the current step have arrived for
//! every driven joint — `JointEfforts.step` equal to the clock's step, or `stamp` equal to the
//! state's stamp: runs are repeatable bit for bit).

use std::{sync::Arc, time::Duration};

use braco_msgs::{topics, Bool, Clock, JointEfforts, JointGoal, JointState, LinkPoses, Service, UInt64};
use braco_robot::Robot;
use braco_runtime::{Error, Node, Queue};
use tokio::sync::{mpsc, oneshot};

use crate::{Sim, SimConfig};

/// `P/sim/reset`.
pub const RESET: Service<JointGoal, Clock> = Service::fixed("sim/reset");
/// `P/sim/pause`.
pub const PAUSE: Service<Bool, Clock> = Service::fixed("sim/pause");
/// `P/sim/step`.
pub const STEP: Service<UInt64, Clock> = Service::fixed("sim/step");

/// How simulated time relates to the wall clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Simulated time follows the wall clock (times `real_time_factor`).
    #[default]
    Realtime,
    /// As fast as the CPU allows.
    Fast,
    /// A step only when every driven joint's effort for that step has arrived.
    Lockstep,
}

impl std::str::FromStr for Mode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "realtime" => Ok(Mode::Realtime),
            "fast" => Ok(Mode::Fast),
            "lockstep" => Ok(Mode::Lockstep),
            o => Err(format!("unknown mode `{o}`: use realtime, fast or lockstep")),
        }
    }
}

/// Settings of the simulator node.
#[derive(Debug, Clone)]
pub struct SimNodeConfig {
    /// Physics settings.
    pub physics: SimConfig,
    /// Time mode.
    pub mode: Mode,
    /// Realtime mode: simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Hz, rate of `P/tf`.
    pub tf_rate: f64,
    /// Initial joint positions (rad or m; `joint_states` order).
    pub initial: Vec<f64>,
    /// Start paused.
    pub paused: bool,
    /// s (simulated and wall-clock) without a command before the simulator brakes (0: never).
    /// 0.05 s: the controllers answer every 1 ms state, so 50 missed answers mean they are
    /// gone. Killing the controller manager mid-way through a step goal, the former 0.25 s let
    /// the last effort drive joint 3 to 5.1 rad/s and 0.22 rad past its goal (the move peaks
    /// at 2.3 rad/s without a fault); with 0.05 s, test_faults.py holds every joint under
    /// 3 rad/s and within 0.15 rad of its path.
    pub command_timeout: f64,
}

/// The brake: when the commands stop, every joint is held where it is.
struct Brake {
    timeout: std::time::Duration,
    /// When the last command came (wall clock, simulated s); none before the first.
    last: Option<(std::time::Instant, f64)>,
    on: bool,
}

impl Brake {
    /// Lets go of every joint if it was braked; true when it was (the caller logs that).
    fn release(&mut self, sim: &mut Sim) -> bool {
        let was = self.on;
        if was {
            sim.release_positions();
            self.on = false;
        }
        was
    }

    /// A command was applied now, at simulated time `t`.
    fn commanded(&mut self, t: f64) {
        self.last = Some((std::time::Instant::now(), t));
    }

    /// Brakes if the commands stopped; true when it did now.
    fn check(&mut self, sim: &mut Sim) -> bool {
        let stale = self.last.is_some_and(|(wall, t)| {
            !self.timeout.is_zero() && wall.elapsed() > self.timeout && sim.time() - t > self.timeout.as_secs_f64()
        });
        if stale && !self.on {
            let names = sim.joint_names();
            let held = sim.positions();
            self.on = sim.set_positions(&names, &held).is_ok();
            return self.on;
        }
        false
    }
}

impl Default for SimNodeConfig {
    fn default() -> Self {
        SimNodeConfig {
            physics: SimConfig::default(),
            mode: Mode::Realtime,
            real_time_factor: 1.0,
            tf_rate: 50.0,
            initial: vec![],
            paused: false,
            command_timeout: 0.05,
        }
    }
}

enum Request {
    Reset(JointGoal, oneshot::Sender<Result<Clock, String>>),
    Pause(bool, oneshot::Sender<Result<Clock, String>>),
    Step(u64, oneshot::Sender<Result<Clock, String>>),
}

/// Starts the simulator node; it runs until the returned task is aborted.
pub async fn spawn(node: Node, robot: Arc<Robot>, config: SimNodeConfig) -> Result<tokio::task::JoinHandle<()>, Error> {
    let sim = Sim::with_positions(&robot, config.physics.clone(), &config.initial)
        .map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?;
    let mut efforts = node.subscriber(&topics::HARDWARE_EFFORT, Queue::Fifo(1024)).await?;
    let mut positions = node.subscriber(&topics::HARDWARE_POSITION, Queue::Fifo(1024)).await?;
    let state_pub = node.publisher(&topics::HARDWARE_STATE).await?;
    let clock_pub = node.publisher(&topics::CLOCK).await?;
    let tf_pub = node.publisher(&topics::TF).await?;
    let (tx, mut rx) = mpsc::channel::<Request>(16);
    let t = tx.clone();
    let reset = node
        .serve(&RESET, move |g: JointGoal| {
            let t = t.clone();
            async move { ask(&t, |s| Request::Reset(g, s)).await }
        })
        .await?;
    let t = tx.clone();
    let pause = node
        .serve(&PAUSE, move |b: Bool| {
            let t = t.clone();
            async move { ask(&t, |s| Request::Pause(b.data, s)).await }
        })
        .await?;
    let t = tx.clone();
    let step = node
        .serve(&STEP, move |n: UInt64| {
            let t = t.clone();
            async move { ask(&t, |s| Request::Step(n.data, s)).await }
        })
        .await?;

    Ok(tokio::spawn(async move {
        let _services = (reset, pause, step);
        let mut sim = sim;
        let names = sim.joint_names();
        let mut paused = config.paused;
        let mut ready = vec![false; names.len()];
        let tf_every = ((1.0 / config.tf_rate.max(1e-3)) / sim.config().dt).round().max(1.0) as u64;
        let wall_start = std::time::Instant::now();
        let mut sim_start = sim.time();
        let mut brake = Brake { timeout: Duration::from_secs_f64(config.command_timeout.max(0.0)), last: None, on: false };
        let publish = |sim: &Sim| {
            let state = JointState {
                stamp: sim.time(),
                name: names.clone(),
                position: sim.positions(),
                velocity: sim.velocities(),
                effort: sim.applied_efforts().to_vec(),
            };
            let clock = Clock { clock: sim.time(), step: sim.steps() };
            let tf = sim.steps().is_multiple_of(tf_every).then(|| {
                let poses = sim.link_poses();
                LinkPoses {
                    stamp: sim.time(),
                    name: poses.iter().map(|(n, _)| n.clone()).collect(),
                    pose: poses.iter().map(|(_, p)| p.into()).collect(),
                }
            });
            (state, clock, tf)
        };
        macro_rules! out {
            ($sim:expr) => {{
                let (state, clock, tf) = publish($sim);
                let _ = state_pub.put(&state).await;
                let _ = clock_pub.put(&clock).await;
                if let Some(tf) = tf {
                    let _ = tf_pub.put(&tf).await;
                }
            }};
        }
        out!(&sim);
        loop {
            // Requests and efforts first, without waiting.
            while let Ok(req) = rx.try_recv() {
                match req {
                    Request::Reset(goal, reply) => {
                        let q = if goal.position.is_empty() { config.initial.clone() } else { goal.position.clone() };
                        let r = if !goal.name.is_empty() && goal.name != names {
                            Err(format!(
                                "reset takes positions in joint_states order ({}) with no names, or exactly those names",
                                names.join(", ")
                            ))
                        } else {
                            Sim::with_positions(&robot, config.physics.clone(), &q).map_err(|e| e.to_string())
                        };
                        match r {
                            Ok(s) => {
                                sim = s;
                                brake.on = false; // a new world: nothing held
                                ready.iter_mut().for_each(|r| *r = false);
                                sim_start = sim.time();
                                out!(&sim);
                                let _ = reply.send(Ok(Clock { clock: sim.time(), step: sim.steps() }));
                            }
                            Err(e) => {
                                let _ = reply.send(Err(e));
                            }
                        }
                    }
                    Request::Pause(p, reply) => {
                        paused = p;
                        let _ = reply.send(Ok(Clock { clock: sim.time(), step: sim.steps() }));
                    }
                    Request::Step(n, reply) => {
                        for _ in 0..n {
                            sim.step();
                            out!(&sim);
                        }
                        let _ = reply.send(Ok(Clock { clock: sim.time(), step: sim.steps() }));
                    }
                }
            }
            // Positions before efforts: a controller sends them first for the same step.
            if apply_positions(&node, &mut sim, &mut positions, &mut brake).await.is_err() {
                return;
            }
            loop {
                match efforts.try_recv().await {
                    Ok(Some(e)) => apply(&node, &mut sim, &e, &mut ready, &mut brake).await,
                    Ok(None) => break,
                    Err(_) => return,
                }
            }
            // Not in lockstep, where no step happens without the controllers' efforts.
            if config.mode != Mode::Lockstep && brake.check(&mut sim) {
                let what = format!(
                    "no command for {:.2} s (is the controller manager gone?): braking, every joint held where it is",
                    config.command_timeout
                );
                node.log(braco_msgs::LogLevel::Warn, "brake", &what).await;
            }
            if paused {
                tokio::select! {
                    r = rx.recv() => match r { Some(r) => { let _ = tx_requeue(&tx, r).await; } None => return },
                    _ = tokio::time::sleep(Duration::from_millis(5)) => {}
                }
                continue;
            }
            match config.mode {
                Mode::Fast => {
                    sim.step();
                    out!(&sim);
                    if sim.steps() % 64 == 0 {
                        tokio::task::yield_now().await;
                    }
                }
                Mode::Lockstep => {
                    if ready.iter().all(|r| *r) {
                        sim.step();
                        ready.iter_mut().for_each(|r| *r = false);
                        out!(&sim);
                    } else {
                        // Wait for efforts (or a request) without spinning. A controller that
                        // joined late missed the state it must answer: say it again.
                        tokio::select! {
                            e = efforts.recv() => match e {
                                Ok(e) => {
                                    // Positions for this step came before these efforts.
                                    if apply_positions(&node, &mut sim, &mut positions, &mut brake).await.is_err() {
                                        return;
                                    }
                                    apply(&node, &mut sim, &e, &mut ready, &mut brake).await
                                }
                                Err(_) => return,
                            },
                            r = rx.recv() => match r { Some(r) => { let _ = tx_requeue(&tx, r).await; } None => return },
                            _ = tokio::time::sleep(Duration::from_millis(200)) => out!(&sim),
                        }
                    }
                }
                Mode::Realtime => {
                    // Run the steps that are due by the wall clock, then sleep a millisecond.
                    let due = sim_start + wall_start.elapsed().as_secs_f64() * config.real_time_factor;
                    let mut n = 0;
                    while sim.time() + sim.config().dt <= due && n < 100 {
                        sim.step();
                        out!(&sim);
                        n += 1;
                    }
                    tokio::time::sleep(Duration::from_millis(1)).await;
                }
            }
        }
    }))
}

async fn tx_requeue(tx: &mpsc::Sender<Request>, r: Request) -> Result<(), ()> {
    tx.send(r).await.map_err(|_| ())
}

async fn ask(tx: &mpsc::Sender<Request>, make: impl FnOnce(oneshot::Sender<Result<Clock, String>>) -> Request) -> Result<Clock, String> {
    let (s, r) = oneshot::channel();
    tx.send(make(s)).await.map_err(|_| "the simulator stopped".to_string())?;
    r.await.map_err(|_| "the simulator stopped".to_string())?
}

/// Applies every waiting position command; bad ones are reported and dropped. `Err` when
/// the subscription is gone.
async fn apply_positions(
    node: &Node,
    sim: &mut Sim,
    positions: &mut braco_runtime::Subscriber<braco_msgs::JointPositions>,
    brake: &mut Brake,
) -> Result<(), ()> {
    while let Some(p) = positions.try_recv().await.map_err(|_| ())? {
        // Released first: the brake's hold would otherwise replace these positions.
        let was_braked = brake.release(sim);
        match sim.set_positions(&p.name, &p.position) {
            Ok(()) => {
                brake.commanded(sim.time());
                released(node, was_braked).await;
            }
            Err(err) => node.report_bad_input(&node.namespace().key(topics::HARDWARE_POSITION.name()), &err).await,
        }
    }
    Ok(())
}

/// Logs a brake released by a command.
async fn released(node: &Node, was_on: bool) {
    if was_on {
        node.log(braco_msgs::LogLevel::Info, "brake", "commands again: the brake is released").await;
    }
}

async fn apply(node: &Node, sim: &mut Sim, e: &JointEfforts, ready: &mut [bool], brake: &mut Brake) {
    if let Err(err) = sim.set_efforts(&e.name, &e.effort) {
        node.report_bad_input(&node.namespace().key(topics::HARDWARE_EFFORT.name()), &err).await;
        return;
    }
    brake.commanded(sim.time());
    released(node, brake.release(sim)).await;
    // In lockstep, efforts count for the step they answer, named by its number or by the
    // stamp of its state (stale ones are applied but do not count).
    if (e.step != 0 && e.step == sim.steps()) || e.stamp == sim.time() {
        let names = sim.joint_names();
        for n in &e.name {
            if let Some(i) = names.iter().position(|x| x == n) {
                ready[i] = true;
            }
        }
    }
}
