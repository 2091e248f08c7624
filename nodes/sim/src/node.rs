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
//!   its controllers inside the physics step; braco's run in another task or process, which a
//!   busy machine can let fall far behind the simulator, and a PID acting on a state that old
//!   drives the arm into oscillation. Waiting instead makes
//!   simulated time slower than the wall clock, as Gazebo's real-time factor drops below 1 on a
//!   loaded machine; a realtime simulator more than 0.1 s behind the wall clock lets the
//!   difference go (it never rushes to catch up) and says so on `rosout` (key `real_time`).

use std::{
    sync::Arc,
    time::{Duration, Instant},
};

use braco_msgs::{
    services::{SIM_PAUSE, SIM_RESET, SIM_STEP},
    topics, Bool, Clock, JointEfforts, JointGoal, JointPositions, JointState, LinkPoses, UInt64,
};
use braco_robot::Robot;
use braco_runtime::{Error, Node, Publisher, Queue, ServiceHandle, Subscriber};
use tokio::sync::{mpsc, oneshot};

use crate::{Sim, SimConfig, SimError};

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
    /// gone; short enough that a controller killed mid-move leaves every joint under 3 rad/s
    /// and within 0.15 rad of its path (`test_faults.py`; docs/benchmarks.md, "Pacing").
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
    /// only those steps, never for the whole timeout (docs/benchmarks.md, "Pacing").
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

/// A service request, handed from the service's task to the loop.
enum Request {
    Reset(JointGoal, oneshot::Sender<Result<Clock, ServiceError>>),
    Pause(bool, oneshot::Sender<Result<Clock, ServiceError>>),
    Step(u64, oneshot::Sender<Result<Clock, ServiceError>>),
}

/// Why a `sim/reset`, `sim/pause` or `sim/step` request was refused (the caller's error reply).
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// The simulator's loop ended before it answered.
    #[error("the simulator stopped")]
    Stopped,
    /// A reset named joints other than `joint_states`'s, or in another order.
    #[error("reset takes positions in joint_states order ({}) with no names, or exactly those names", names.join(", "))]
    ResetNames {
        /// The simulator's joints, in `joint_states` order.
        names: Vec<String>,
    },
    /// The world could not be made at the positions given.
    #[error(transparent)]
    Reset(#[from] SimError),
}

/// A subscription or the request channel closed: the node is being dropped, its loop ends.
#[derive(Debug)]
struct Stopped;

/// What woke a wait for the controllers.
enum Woke {
    Efforts(Result<JointEfforts, Error>),
    Request(Option<Request>),
    Timeout,
}

/// The keys the simulator reads and writes.
struct Io {
    efforts: Subscriber<JointEfforts>,
    positions: Subscriber<JointPositions>,
    state: Publisher<JointState>,
    clock: Publisher<Clock>,
    tf: Publisher<LinkPoses>,
}

/// The simulator node: its configuration, what it hears and says, and the state of its loop.
/// [`SimNode::new`] declares everything, [`SimNode::turn`] is one pass of the loop (the
/// requests and commands that came, then a step or a wait, by the time mode), [`SimNode::run`]
/// turns until the node is dropped.
pub struct SimNode {
    node: Node,
    robot: Arc<Robot>,
    config: SimNodeConfig,
    sim: Sim,
    io: Io,
    requests: mpsc::Receiver<Request>,
    /// Requests that came while the loop waited for the controllers, handled first.
    pending: std::collections::VecDeque<Request>,
    _services: [ServiceHandle; 3],
    /// `joint_states` order.
    names: Vec<String>,
    paused: bool,
    /// Lockstep: which joints' efforts for the current step have come.
    ready: Vec<bool>,
    /// Steps between two `tf`s.
    tf_every: u64,
    /// Realtime: the simulated time due is `sim_start` plus the wall-clock time since
    /// `wall_start`, times the real-time factor.
    wall_start: Instant,
    sim_start: f64,
    commands: Commands,
    slow: Slowdown,
}

impl std::fmt::Debug for SimNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimNode")
            .field("node", &self.node.name())
            .field("time", &self.sim.time())
            .field("paused", &self.paused)
            .finish_non_exhaustive()
    }
}

/// Starts the simulator node; it runs until the returned task is aborted.
pub async fn spawn(node: Node, robot: Arc<Robot>, config: SimNodeConfig) -> Result<tokio::task::JoinHandle<()>, Error> {
    let sim = SimNode::new(node, robot, config).await?;
    Ok(tokio::spawn(sim.run()))
}

impl SimNode {
    /// Builds the world and declares the node's topics and services.
    pub async fn new(node: Node, robot: Arc<Robot>, config: SimNodeConfig) -> Result<SimNode, Error> {
        let sim = Sim::with_positions(&robot, config.physics.clone(), &config.initial)
            .map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?;
        let io = Io {
            efforts: node.subscriber(&topics::HARDWARE_EFFORT, Queue::Fifo(1024)).await?,
            positions: node.subscriber(&topics::HARDWARE_POSITION, Queue::Fifo(1024)).await?,
            state: node.publisher(&topics::HARDWARE_STATE).await?,
            clock: node.publisher(&topics::CLOCK).await?,
            tf: node.publisher(&topics::TF).await?,
        };
        let (tx, requests) = mpsc::channel::<Request>(16);
        let t = tx.clone();
        let reset = node
            .serve(&SIM_RESET, move |g: JointGoal| {
                let t = t.clone();
                async move { ask(&t, |s| Request::Reset(g, s)).await }
            })
            .await?;
        let t = tx.clone();
        let pause = node
            .serve(&SIM_PAUSE, move |b: Bool| {
                let t = t.clone();
                async move { ask(&t, |s| Request::Pause(b.data, s)).await }
            })
            .await?;
        let step = node
            .serve(&SIM_STEP, move |n: UInt64| {
                let t = tx.clone();
                async move { ask(&t, |s| Request::Step(n.data, s)).await }
            })
            .await?;
        let names = sim.joint_names();
        let tf_every = ((1.0 / config.tf_rate.max(1e-3)) / sim.config().dt).round().max(1.0) as u64;
        Ok(SimNode {
            ready: vec![false; names.len()],
            paused: config.paused,
            commands: Commands::new(&config),
            wall_start: Instant::now(),
            sim_start: sim.time(),
            slow: Slowdown::default(),
            pending: Default::default(),
            _services: [reset, pause, step],
            node,
            robot,
            config,
            sim,
            io,
            requests,
            names,
            tf_every,
        })
    }

    /// Publishes the world's first state, then turns until a subscription closes (the node
    /// was dropped).
    pub async fn run(mut self) {
        self.publish().await;
        while self.turn().await.is_ok() {}
    }

    /// The simulated time, s.
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// One pass of the loop: the requests and commands that came (without waiting), the brake
    /// if the commands stopped, then, by the time mode, a step or a wait for the controllers.
    async fn turn(&mut self) -> Result<(), Stopped> {
        while let Some(req) = self.pending.pop_front() {
            self.handle(req).await;
        }
        while let Ok(req) = self.requests.try_recv() {
            self.handle(req).await;
        }
        // Positions before efforts: a controller sends them first for the same step.
        self.take_positions().await?;
        while let Some(e) = self.io.efforts.try_recv().await.map_err(|_| Stopped)? {
            self.apply(&e).await;
        }
        // Not in lockstep, where no step happens without the controllers' efforts.
        if self.config.mode != Mode::Lockstep && self.commands.check(&mut self.sim) {
            let what = format!(
                "no command for {:.2} s (is the controller manager gone?): braking, every joint held where it is",
                self.config.command_timeout
            );
            self.node.log(braco_msgs::LogLevel::Warn, "brake", &what).await;
        }
        if self.paused {
            let woke = tokio::select! {
                r = self.requests.recv() => Woke::Request(r),
                _ = tokio::time::sleep(Duration::from_millis(5)) => Woke::Timeout,
            };
            return match woke {
                Woke::Request(Some(r)) => {
                    self.pending.push_back(r);
                    Ok(())
                }
                Woke::Request(None) => Err(Stopped),
                _ => Ok(()),
            };
        }
        match self.config.mode {
            Mode::Fast => match self.commands.wait(&self.sim) {
                Some(limit) => {
                    self.wait_for_efforts(limit).await?;
                }
                None => {
                    self.step().await;
                    if self.sim.steps().is_multiple_of(64) {
                        tokio::task::yield_now().await;
                    }
                }
            },
            Mode::Lockstep => {
                if self.ready.iter().all(|r| *r) {
                    self.ready.iter_mut().for_each(|r| *r = false);
                    self.step().await;
                } else if self.wait_for_efforts(Duration::from_millis(200)).await? {
                    // A controller that joined late missed the state it must answer: say it again.
                    self.publish().await;
                }
            }
            Mode::Realtime => {
                // Run the steps that are due by the wall clock (as far as the controllers
                // keep up), then sleep a millisecond, or wait for the controllers' answer.
                let due = self.sim_start + self.wall_start.elapsed().as_secs_f64() * self.config.real_time_factor;
                let mut n = 0;
                while self.sim.time() + self.sim.config().dt <= due && n < 100 && self.commands.wait(&self.sim).is_none() {
                    self.step().await;
                    n += 1;
                }
                let wait = self.commands.wait(&self.sim);
                let behind = due - self.sim.time();
                if behind > SLIP {
                    // Behind by more than a burst: let it go, and say so (not more often than every 10 s).
                    (self.wall_start, self.sim_start) = (Instant::now(), self.sim.time());
                    if let Some(what) = self.slow.fell_behind(behind / self.config.real_time_factor, wait.is_some()) {
                        self.node.log(braco_msgs::LogLevel::Warn, "real_time", &what).await;
                    }
                }
                match wait {
                    Some(limit) => {
                        self.wait_for_efforts(limit).await?;
                    }
                    None => tokio::time::sleep(Duration::from_millis(1)).await,
                }
            }
        }
        Ok(())
    }

    /// One physics step, then its state.
    async fn step(&mut self) {
        self.sim.step();
        self.publish().await;
    }

    /// `hardware/state` and `clock` of the current step, and `tf` when it is due.
    async fn publish(&self) {
        let sim = &self.sim;
        let state = JointState {
            stamp: sim.time(),
            name: self.names.clone(),
            position: sim.positions(),
            velocity: sim.velocities(),
            effort: sim.applied_efforts().to_vec(),
        };
        self.io.state.publish(&state).await;
        self.io.clock.publish(&Clock { clock: sim.time(), step: sim.steps() }).await;
        if sim.steps().is_multiple_of(self.tf_every) {
            let poses = sim.link_poses();
            let tf = LinkPoses {
                stamp: sim.time(),
                name: poses.iter().map(|(n, _)| n.clone()).collect(),
                pose: poses.iter().map(|(_, p)| p.into()).collect(),
            };
            self.io.tf.publish(&tf).await;
        }
    }

    /// A service request: reset, pause or step; answered with the clock, or why not.
    async fn handle(&mut self, req: Request) {
        let (reply, result) = match req {
            Request::Reset(goal, reply) => {
                let r = self.reset(&goal).await;
                (reply, r)
            }
            Request::Pause(p, reply) => {
                self.paused = p;
                (reply, Ok(self.clock()))
            }
            Request::Step(n, reply) => {
                for _ in 0..n {
                    self.step().await;
                }
                (reply, Ok(self.clock()))
            }
        };
        if reply.send(result).is_err() {
            tracing::debug!("sim: a service caller left before its answer");
        }
    }

    fn clock(&self) -> Clock {
        Clock { clock: self.sim.time(), step: self.sim.steps() }
    }

    /// A new world at the goal's positions (`joint_states` order; none: the initial ones).
    async fn reset(&mut self, goal: &JointGoal) -> Result<Clock, ServiceError> {
        let q = if goal.position.is_empty() { self.config.initial.clone() } else { goal.position.clone() };
        if !goal.name.is_empty() && goal.name != self.names {
            return Err(ServiceError::ResetNames { names: self.names.clone() });
        }
        self.sim = Sim::with_positions(&self.robot, self.config.physics.clone(), &q)?;
        self.commands.reset(&self.sim);
        self.ready.iter_mut().for_each(|r| *r = false);
        (self.wall_start, self.sim_start) = (Instant::now(), self.sim.time());
        self.publish().await;
        Ok(self.clock())
    }

    /// Waits at most `limit` for the next efforts (applied, with the positions that came
    /// before them) or a request (kept for the next turn); true if neither came.
    async fn wait_for_efforts(&mut self, limit: Duration) -> Result<bool, Stopped> {
        let woke = tokio::select! {
            e = self.io.efforts.recv() => Woke::Efforts(e),
            r = self.requests.recv() => Woke::Request(r),
            _ = tokio::time::sleep(limit) => Woke::Timeout,
        };
        match woke {
            Woke::Efforts(Ok(e)) => {
                self.take_positions().await?;
                self.apply(&e).await;
                Ok(false)
            }
            Woke::Request(Some(r)) => {
                self.pending.push_back(r);
                Ok(false)
            }
            Woke::Efforts(Err(_)) | Woke::Request(None) => Err(Stopped),
            Woke::Timeout => Ok(true),
        }
    }

    /// Applies every waiting position command; bad ones are reported and dropped.
    async fn take_positions(&mut self) -> Result<(), Stopped> {
        while let Some(p) = self.io.positions.try_recv().await.map_err(|_| Stopped)? {
            // Released first: the brake's hold would otherwise replace these positions.
            let was_braked = self.commands.release(&mut self.sim);
            match self.sim.set_positions(&p.name, &p.position) {
                Ok(()) => {
                    self.commands.commanded(&self.sim, p.stamp, p.step);
                    self.released(was_braked).await;
                }
                Err(err) => self.node.report_bad_input(&topics::HARDWARE_POSITION.key(self.node.namespace()), &err).await,
            }
        }
        Ok(())
    }

    /// Applies efforts; bad ones are reported and dropped. In lockstep, efforts count for the
    /// step they answer, named by its number or by the stamp of its state (stale ones are
    /// applied but do not count).
    async fn apply(&mut self, e: &JointEfforts) {
        if let Err(err) = self.sim.set_efforts(&e.name, &e.effort) {
            self.node.report_bad_input(&topics::HARDWARE_EFFORT.key(self.node.namespace()), &err).await;
            return;
        }
        self.commands.commanded(&self.sim, e.stamp, e.step);
        let was_braked = self.commands.release(&mut self.sim);
        self.released(was_braked).await;
        if (e.step != 0 && e.step == self.sim.steps()) || e.stamp == self.sim.time() {
            for n in &e.name {
                if let Some(i) = self.names.iter().position(|x| x == n) {
                    self.ready[i] = true;
                }
            }
        }
    }

    /// Logs a brake released by a command.
    async fn released(&self, was_on: bool) {
        if was_on {
            self.node.log(braco_msgs::LogLevel::Info, "brake", "commands again: the brake is released").await;
        }
    }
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

async fn ask(
    tx: &mpsc::Sender<Request>,
    make: impl FnOnce(oneshot::Sender<Result<Clock, ServiceError>>) -> Request,
) -> Result<Clock, ServiceError> {
    let (s, r) = oneshot::channel();
    tx.send(make(s)).await.map_err(|_| ServiceError::Stopped)?;
    r.await.map_err(|_| ServiceError::Stopped)?
}
