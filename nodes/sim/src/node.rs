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
//!   it resumes. A simulator that waits for its controllers' answer (below) brakes once the
//!   timeout of wall-clock time has passed without one: simulated time stood still meanwhile.
//!
//! Time modes ([`Mode`]): `realtime` (scaled by `real_time_factor`), `fast` (as fast as it
//! can), `lockstep` (a step happens only when efforts for the current step have arrived for
//! every driven joint — `JointEfforts.step` equal to the clock's step, or `stamp` equal to the
//! state's stamp: runs are repeatable bit for bit).
//!
//! - never runs far ahead of its controllers: in `realtime` and `fast`, once a command has
//!   named the state it answers (its `step`, or its `stamp`), the simulator takes at most
//!   `max_control_delay` seconds of steps past the newest state answered, then waits for the
//!   next answer (at most `command_timeout`, after which it runs on and brakes). Gazebo runs
//!   its controllers inside the physics step; braco's run in another task or process, and a
//!   busy machine once let them fall a whole second behind the simulator (1024 queued states):
//!   a PID acting on a state that old drives the arm into oscillation. Waiting instead makes
//!   simulated time slower than the wall clock, as Gazebo's real-time factor drops below 1 on a
//!   loaded machine; a realtime simulator more than 0.1 s behind the wall clock lets the
//!   difference go (it never rushes to catch up) and says so on `rosout` (key `real_time`).

use std::{
    sync::Arc,
    time::{Duration, Instant},
};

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
    /// s, realtime and fast modes: how far the simulation may run past the newest state its
    /// controllers answered before it waits for them (0: never waits). 0.002 s, two steps at
    /// 1 kHz: the controller manager in the same process answers within a step, and one more
    /// lets it compute while the simulator steps. The demo's PD gains (p 3000, d 700) on
    /// arm_model's last joint leave only milliseconds of delay margin.
    pub max_control_delay: f64,
}

/// The longest wait for a controller's answer when `command_timeout` is 0 (never brake).
const LONGEST_WAIT: Duration = Duration::from_millis(50);

/// A realtime simulator this far behind the wall clock lets the difference go, s.
const SLIP: f64 = 0.1;

/// What the simulator knows of its commands: when the last came, which state it answered
/// (the pace: how far the simulation may run ahead), and whether the brake holds the arm.
struct Commands {
    /// Brake after this long without a command, simulated and wall-clock (zero: never).
    timeout: Duration,
    /// Steps the simulation may take past the newest state answered (0: no limit).
    max_lead: u64,
    /// When the last command came (wall clock, simulated s); none before the first.
    last: Option<(Instant, f64)>,
    /// The step whose state the newest command answered; none before one named its state.
    answered: Option<u64>,
    /// The brake holds every joint.
    braked: bool,
}

impl Commands {
    fn new(config: &SimNodeConfig) -> Commands {
        let dt = config.physics.dt;
        let max_lead = if config.max_control_delay > 0.0 { (config.max_control_delay / dt).round().max(1.0) as u64 } else { 0 };
        Commands { timeout: Duration::from_secs_f64(config.command_timeout.max(0.0)), max_lead, last: None, answered: None, braked: false }
    }

    /// Lets go of every joint if it was braked; true when it was (the caller logs that).
    fn release(&mut self, sim: &mut Sim) -> bool {
        let was = self.braked;
        if was {
            sim.release_positions();
            self.braked = false;
        }
        was
    }

    /// A command was applied now. It answers the state of `step` when that is not 0, else the
    /// state stamped `stamp` when that is not 0; an answer to no state of this world (a stamp
    /// ahead of it, from before a reset) does not count.
    fn commanded(&mut self, sim: &Sim, stamp: f64, step: u64) {
        self.last = Some((Instant::now(), sim.time()));
        let answers = match (step, stamp) {
            (0, t) if t > 0.0 => Some((t / sim.config().dt).round() as u64),
            (0, _) => None,
            (s, _) => Some(s),
        };
        if let Some(a) = answers.filter(|a| *a <= sim.steps()) {
            self.answered = Some(a);
        }
    }

    /// A new world (a reset): nothing held, no state answered yet; the brake counts from now.
    fn reset(&mut self, sim: &Sim) {
        self.braked = false;
        self.answered = None;
        self.last = self.last.map(|(wall, _)| (wall, sim.time()));
    }

    /// Brakes if the commands stopped; true when it did now. They stopped when none came for
    /// the timeout of wall-clock time and, either, of simulated time too, or while the
    /// simulation waited for the controllers' answer (pacing: it has run `max_lead` steps past
    /// the newest state answered). In the second case the last effort has driven the arm for
    /// only those steps: waiting out the wall clock first and then stepping on the stale effort
    /// for the whole timeout let a controller manager killed mid-move speed joint 3 from
    /// 2.3 rad/s to 3.0 (test_faults.py, CI, 2026-12-17).
    fn check(&mut self, sim: &mut Sim) -> bool {
        let waiting = self.lead(sim).is_some_and(|lead| lead >= self.max_lead);
        let stale = self.last.is_some_and(|(wall, t)| {
            !self.timeout.is_zero() && wall.elapsed() > self.timeout && (waiting || sim.time() - t > self.timeout.as_secs_f64())
        });
        if stale && !self.braked {
            let names = sim.joint_names();
            let held = sim.positions();
            self.braked = sim.set_positions(&names, &held).is_ok();
            return self.braked;
        }
        false
    }

    /// Steps the simulation has taken past the newest state answered, when it paces itself
    /// (`max_lead` is not 0) and a command has named the state it answers.
    fn lead(&self, sim: &Sim) -> Option<u64> {
        self.answered.filter(|_| self.max_lead > 0).map(|a| sim.steps().saturating_sub(a))
    }

    /// How long to wait for the controllers before the next step; none when the simulation
    /// may step now: it is less than `max_lead` steps past the newest state answered, or the
    /// controllers are gone (no command for the timeout: the simulation runs on and brakes),
    /// or their last answer is older than the timeout (not a live loop: a replayed bag).
    fn wait(&self, sim: &Sim) -> Option<Duration> {
        let (Some((wall, _)), Some(lead)) = (self.last, self.lead(sim)) else { return None };
        if self.braked {
            return None;
        }
        let limit = if self.timeout.is_zero() { LONGEST_WAIT } else { self.timeout };
        if lead < self.max_lead || lead as f64 * sim.config().dt > limit.as_secs_f64() {
            return None;
        }
        limit.checked_sub(wall.elapsed()).filter(|w| !w.is_zero())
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
            max_control_delay: 0.002,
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
        // Realtime: the simulated time due is `sim_start` plus the wall-clock time since
        // `wall_start`, times the real-time factor.
        let (mut wall_start, mut sim_start) = (Instant::now(), sim.time());
        let mut commands = Commands::new(&config);
        let mut slow = Slowdown::default();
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
                                commands.reset(&sim);
                                ready.iter_mut().for_each(|r| *r = false);
                                (wall_start, sim_start) = (Instant::now(), sim.time());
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
            if apply_positions(&node, &mut sim, &mut positions, &mut commands).await.is_err() {
                return;
            }
            loop {
                match efforts.try_recv().await {
                    Ok(Some(e)) => apply(&node, &mut sim, &e, &mut ready, &mut commands).await,
                    Ok(None) => break,
                    Err(_) => return,
                }
            }
            // Not in lockstep, where no step happens without the controllers' efforts.
            if config.mode != Mode::Lockstep && commands.check(&mut sim) {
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
            // Waits at most `$limit` for the next efforts (applied, with the positions that came
            // before them) or a request (queued again for the top of the loop); true if neither came.
            macro_rules! wait_for_efforts {
                ($limit:expr) => {
                    tokio::select! {
                        e = efforts.recv() => match e {
                            Ok(e) => {
                                if apply_positions(&node, &mut sim, &mut positions, &mut commands).await.is_err() {
                                    return;
                                }
                                apply(&node, &mut sim, &e, &mut ready, &mut commands).await;
                                false
                            }
                            Err(_) => return,
                        },
                        r = rx.recv() => match r { Some(r) => { let _ = tx_requeue(&tx, r).await; false } None => return },
                        _ = tokio::time::sleep($limit) => true,
                    }
                };
            }
            match config.mode {
                Mode::Fast => match commands.wait(&sim) {
                    Some(limit) => {
                        wait_for_efforts!(limit);
                    }
                    None => {
                        sim.step();
                        out!(&sim);
                        if sim.steps() % 64 == 0 {
                            tokio::task::yield_now().await;
                        }
                    }
                },
                Mode::Lockstep => {
                    if ready.iter().all(|r| *r) {
                        sim.step();
                        ready.iter_mut().for_each(|r| *r = false);
                        out!(&sim);
                    } else if wait_for_efforts!(Duration::from_millis(200)) {
                        // A controller that joined late missed the state it must answer: say it again.
                        out!(&sim);
                    }
                }
                Mode::Realtime => {
                    // Run the steps that are due by the wall clock (as far as the controllers
                    // keep up), then sleep a millisecond, or wait for the controllers' answer.
                    let due = sim_start + wall_start.elapsed().as_secs_f64() * config.real_time_factor;
                    let mut n = 0;
                    while sim.time() + sim.config().dt <= due && n < 100 && commands.wait(&sim).is_none() {
                        sim.step();
                        out!(&sim);
                        n += 1;
                    }
                    let wait = commands.wait(&sim);
                    let behind = due - sim.time();
                    if behind > SLIP {
                        // Behind by more than a burst: let it go, and say so (not more often than every 10 s).
                        (wall_start, sim_start) = (Instant::now(), sim.time());
                        if let Some(what) = slow.fell_behind(behind / config.real_time_factor, wait.is_some()) {
                            node.log(braco_msgs::LogLevel::Warn, "real_time", &what).await;
                        }
                    }
                    match wait {
                        Some(limit) => {
                            wait_for_efforts!(limit);
                        }
                        None => tokio::time::sleep(Duration::from_millis(1)).await,
                    }
                }
            }
        }
    }))
}

/// A realtime simulator's time lost to the wall clock, reported at most every 10 s.
#[derive(Default)]
struct Slowdown {
    /// Wall-clock seconds lost since the last report, and how many of those losses came
    /// while the simulator waited for its controllers.
    lost: f64,
    waiting: u32,
    losses: u32,
    reported: Option<Instant>,
}

impl Slowdown {
    /// `s` seconds lost now; the report to log, when one is due.
    fn fell_behind(&mut self, s: f64, waiting: bool) -> Option<String> {
        self.lost += s;
        self.losses += 1;
        self.waiting += u32::from(waiting);
        let due = self.reported.is_none_or(|t| t.elapsed() >= Duration::from_secs(10));
        if !due {
            return None;
        }
        let why = if self.waiting * 2 >= self.losses {
            "it waited for the controllers' answers (they run late: a busy machine, or a slow link)"
        } else {
            "the machine does not keep up (is it busy?)"
        };
        let what = format!(
            "the simulation fell {:.2} s behind the wall clock{}: {why}; simulated time runs slower than real time",
            self.lost,
            match self.reported {
                Some(t) => format!(" in the last {:.0} s", t.elapsed().as_secs_f64()),
                None => String::new(),
            }
        );
        (self.lost, self.waiting, self.losses, self.reported) = (0.0, 0, 0, Some(Instant::now()));
        Some(what)
    }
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
    commands: &mut Commands,
) -> Result<(), ()> {
    while let Some(p) = positions.try_recv().await.map_err(|_| ())? {
        // Released first: the brake's hold would otherwise replace these positions.
        let was_braked = commands.release(sim);
        match sim.set_positions(&p.name, &p.position) {
            Ok(()) => {
                commands.commanded(sim, p.stamp, p.step);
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

async fn apply(node: &Node, sim: &mut Sim, e: &JointEfforts, ready: &mut [bool], commands: &mut Commands) {
    if let Err(err) = sim.set_efforts(&e.name, &e.effort) {
        node.report_bad_input(&node.namespace().key(topics::HARDWARE_EFFORT.name()), &err).await;
        return;
    }
    commands.commanded(sim, e.stamp, e.step);
    released(node, commands.release(sim)).await;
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
