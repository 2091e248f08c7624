//! The Zenoh side of the logger: one subscription per robot namespace (`P/**`), each
//! sample decoded by its key and handed to the [`Scene`].
//!
//! The logger reads, never writes (but for its own reports on `P/rosout`), so a teacher's
//! logger can watch every student's robot.

use std::{
    collections::{BTreeMap, HashMap},
    sync::Arc,
    time::Duration,
};

use braco_kinematics::Chain;
use braco_msgs::{
    topics, JointControllerState, JointGoal, JointState, LinkPoses, Log, LogLevel, Message, MotionResult, MotionStatus, PlanGoal,
    PlanResult, PlanningScene, PoseGoal, StepResponse,
};
use braco_robot::Robot;
use braco_runtime::{Error, Namespace, Node};
use nalgebra::{Isometry3, Point3};
use rerun::{RecordingStream, TextLogLevel};

use crate::{
    scene::{child, Scene},
    viewer::{Recording, Sinks},
    TIMELINE,
};

/// When `P/tf` has been silent this long (simulated s), link poses come from FK of
/// `P/joint_states` instead (a real arm, or a simulator without tf).
const TF_SILENCE: f64 = 0.5;
/// High-rate or duplicate topics, not decoded: the picture is made from joint_states and tf.
fn ignored(topic: &str) -> bool {
    topics::is_hardware(topic) || topic == topics::EE_POSE.name()
}
/// The logger's queue per namespace (samples); beyond it samples are dropped and counted.
const QUEUE: usize = 4096;
/// How often the logger says what it dropped, if it dropped anything.
const DROP_REPORT: Duration = Duration::from_secs(5);

/// What the logger shows and where it sends it.
#[derive(Debug, Clone, Default)]
pub struct LoggerConfig {
    /// Where the recording goes.
    pub sinks: Sinks,
    /// The robot namespaces to show (a classroom: `lab/alice/arm_model`, …); empty: the
    /// node's own.
    pub namespaces: Vec<String>,
}

/// A running logger; [`Logger::finish`] completes the file before the process exits.
#[derive(Clone)]
pub struct Logger {
    recording: Recording,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger").finish_non_exhaustive()
    }
}

impl Logger {
    /// Sends what is buffered and closes the .rrd file (viewers stay connected).
    pub fn finish(&self) {
        self.recording.finish();
    }

    /// The recording, for callers that log more.
    pub fn recording(&self) -> &RecordingStream {
        &self.recording.rec
    }
}

/// Starts the logger for `robot` in `config.namespaces`, or the node's own namespace.
pub async fn spawn(node: Node, robot: Arc<Robot>, config: LoggerConfig) -> Result<(Logger, Vec<tokio::task::JoinHandle<()>>), Error> {
    let mut watched = Vec::new();
    if config.namespaces.is_empty() {
        watched.push(node.namespace().clone());
    }
    for ns in &config.namespaces {
        let ns = Namespace::new(ns).map_err(|e| Error::Setup { node: node.name().into(), reason: format!("namespace `{ns}`: {e}") })?;
        if !watched.contains(&ns) {
            watched.push(ns);
        }
    }
    let namespaces: Vec<String> = watched.iter().map(|ns| ns.to_string()).collect();
    let name = namespaces.join(", ");
    let recording = Recording::open(&config.sinks, &name).map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?;
    let rec = recording.rec.clone();
    let chain = Arc::new(Chain::new(&robot, None).map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?);
    let statics: Vec<Scene> = namespaces.iter().map(|ns| Scene::new(ns, robot.clone())).collect();
    let in_page = config.sinks.serve.is_some();
    // The arm's framing, worked out once (it reads every mesh vertex); a viewer that comes
    // back gets the same.
    let eye = start_eye(&robot);
    send_layout(&rec, eye, &namespaces, in_page);
    for s in &statics {
        warn_on(s.log_static(&rec));
    }

    let mut tasks = Vec::new();
    // A classroom's logger asks only for what it draws: `P/**` would bring every student's
    // 1 kHz hardware/state, hardware/effort and clock through the router just to drop them.
    let watch_all = config.namespaces.is_empty();
    for ns in &watched {
        let keys: Vec<String> = if watch_all { vec![ns.everything()] } else { topics::drawn(ns) };
        let inbox = Inbox::subscribe(&node, keys).await?;
        let state = Watched::new(ns, robot.clone(), chain.clone(), rec.clone(), node.clone());
        tasks.push(tokio::spawn(state.run(inbox)));
    }

    // Viewers that come late or come back get the robot and the layout again.
    let watch = recording.clone();
    let names = namespaces.clone();
    tasks.push(tokio::spawn(async move {
        let mut tick = tokio::time::interval(Duration::from_secs(1));
        loop {
            tick.tick().await;
            watch.poll();
            if watch.take_reconnected() {
                send_layout(&watch.rec, eye, &names, in_page);
                for s in &statics {
                    warn_on(s.log_static(&watch.rec));
                }
            }
        }
    }));
    Ok((Logger { recording }, tasks))
}

/// The 3D view's eye on `robot` where the simulator starts it: its `<ros2_control>` initial
/// values, else every joint at zero (a launch's own `initial:` is not seen here).
fn start_eye(robot: &Robot) -> Option<crate::blueprint::Eye> {
    let mut start = robot.initial_positions();
    start.resize(robot.movable_joints().len(), 0.0);
    crate::blueprint::Eye::framing(robot, &start)
}

/// Sends the default layout ([`crate::blueprint::layout`]) to the recording's viewers, its 3D
/// view looking through `eye`.
fn send_layout(rec: &RecordingStream, eye: Option<crate::blueprint::Eye>, namespaces: &[String], in_page: bool) {
    let (blueprint, arm_view) = crate::blueprint::layout(namespaces, in_page);
    if let Err(e) = crate::blueprint::send(rec, &blueprint, &arm_view, eye) {
        tracing::warn!("logger: the layout could not be sent: {e}");
    }
}

fn warn_on(r: rerun::RecordingStreamResult<()>) {
    if let Err(e) = r {
        tracing::warn!("logger: rerun refused a log call: {e}");
    }
}

/// A namespace's samples, queued by Zenoh's callback: a full queue drops the sample and
/// counts it, so that a logger that cannot keep up (a slow viewer, a whole classroom) never
/// holds up the network; its recording is downsampled, and it says so.
struct Inbox {
    samples: tokio::sync::mpsc::Receiver<zenoh::sample::Sample>,
    /// Samples dropped since the last report, by key.
    dropped: Arc<std::sync::Mutex<BTreeMap<String, u64>>>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

impl Inbox {
    /// One subscription per key expression in `keys`, all into one queue.
    async fn subscribe(node: &Node, keys: Vec<String>) -> Result<Inbox, Error> {
        let (tx, samples) = tokio::sync::mpsc::channel::<zenoh::sample::Sample>(QUEUE);
        let dropped = Arc::new(std::sync::Mutex::new(BTreeMap::<String, u64>::new()));
        let mut subscribers = Vec::new();
        for key in keys {
            let (tx, counter) = (tx.clone(), dropped.clone());
            let sub = node
                .session()
                .declare_subscriber(key.clone())
                .callback(move |sample| {
                    if let Err(tokio::sync::mpsc::error::TrySendError::Full(sample)) = tx.try_send(sample) {
                        if let Ok(mut d) = counter.lock() {
                            *d.entry(sample.key_expr().as_str().to_string()).or_insert(0) += 1;
                        }
                    }
                })
                .await
                .map_err(|e| Error::zenoh(&key, e))?;
            subscribers.push(sub);
        }
        Ok(Inbox { samples, dropped, _subscribers: subscribers })
    }

    /// What was dropped since the last call, by key.
    fn take_dropped(&self) -> BTreeMap<String, u64> {
        std::mem::take(&mut *self.dropped.lock().unwrap_or_else(|e| e.into_inner()))
    }
}

/// One namespace being watched: [`Watched::new`], [`Watched::turn`] for each sample,
/// [`Watched::run`] until its subscriptions end.
struct Watched {
    /// `P`.
    namespace: Namespace,
    scene: Scene,
    chain: Arc<Chain>,
    rec: RecordingStream,
    node: Node,
    /// The latest stamp seen: the time of messages without one (goals).
    now: f64,
    /// The stamp of the latest `P/tf`.
    last_tf: Option<f64>,
    /// The time of the latest log entry, s of sim time.
    last_text: f64,
    /// Bad messages per key, so that a flood is reported once in a while, not each time.
    bad: HashMap<String, u64>,
    /// Each movable joint's index in the robot's movable-joint order.
    movable: HashMap<String, usize>,
    /// Whether a message of this namespace has come yet.
    seen: bool,
    /// The planning scene last drawn, and its obstacles' names.
    obstacles: (Option<PlanningScene>, Vec<String>),
}

impl Watched {
    fn new(ns: &Namespace, robot: Arc<Robot>, chain: Arc<Chain>, rec: RecordingStream, node: Node) -> Watched {
        let movable = robot.movable_joint_names().into_iter().enumerate().map(|(i, n)| (n, i)).collect();
        Watched {
            namespace: ns.clone(),
            scene: Scene::new(ns.as_str(), robot),
            chain,
            rec,
            node,
            now: 0.0,
            last_tf: None,
            last_text: 0.0,
            bad: HashMap::new(),
            movable,
            seen: false,
            obstacles: (None, Vec::new()),
        }
    }

    /// Draws what comes in `inbox` until it closes; says what it dropped every
    /// [`DROP_REPORT`].
    async fn run(mut self, mut inbox: Inbox) {
        let mut report = tokio::time::interval(DROP_REPORT);
        let mut handled = 0u64;
        loop {
            tokio::select! {
                s = inbox.samples.recv() => match s {
                    Some(sample) => {
                        handled += 1;
                        self.turn(&sample).await;
                    }
                    None => return,
                },
                _ = report.tick() => self.report_dropped(inbox.take_dropped(), std::mem::take(&mut handled)).await,
            }
        }
    }

    /// One sample: decoded by its key and drawn, or reported.
    async fn turn(&mut self, sample: &zenoh::sample::Sample) {
        let key = sample.key_expr().as_str();
        let Some(topic) = self.namespace.relative(key) else { return };
        if ignored(topic) {
            return;
        }
        if !self.seen {
            self.seen = true;
            tracing::info!("logger: {} is here (first message: {topic})", self.namespace);
        }
        let encoding = sample.encoding().to_string();
        if let Err(problem) = self.handle(topic, &sample.payload().to_bytes(), &encoding) {
            self.bad_input(key, &problem).await;
        }
    }

    fn at(&mut self, stamp: f64) {
        if stamp.is_finite() {
            self.now = stamp;
        }
        self.rec.set_duration_secs(TIMELINE, self.now);
    }

    fn path(&self, rest: &str) -> rerun::EntityPath {
        child(self.scene.root(), rest)
    }

    fn scalar(&self, rest: &str, value: f64) {
        if value.is_finite() {
            warn_on(self.rec.log(self.path(rest), &rerun::Scalars::single(value)));
        }
    }

    /// One entry of `P/log`. Its entries come from several nodes, whose stamps can be a few
    /// steps apart (a result is stamped with the kinematics node's latest joint state, older
    /// than the logger's); an entry is never put before the previous one, so the log stays in
    /// order on the timeline, as rerun wants each entity's timeline.
    fn text(&mut self, level: &str, text: String) {
        let t = self.now.max(self.last_text);
        self.last_text = t;
        self.rec.set_duration_secs(TIMELINE, t);
        warn_on(self.rec.log(self.path("log"), &rerun::TextLog::new(text).with_level(TextLogLevel::from(level))));
        self.rec.set_duration_secs(TIMELINE, self.now);
    }

    /// Logs one message; `Err` says what was wrong with it.
    fn handle(&mut self, topic: &str, payload: &[u8], encoding: &str) -> Result<(), String> {
        fn decode<T: Message>(payload: &[u8], encoding: &str) -> Result<T, String> {
            T::decode(payload, Some(encoding)).map_err(|e| e.to_string())
        }
        match topic {
            "joint_states" => self.joint_states(&decode::<JointState>(payload, encoding)?),
            "tf" => self.tf(&decode::<LinkPoses>(payload, encoding)?),
            "rosout" => {
                let m: Log = decode(payload, encoding)?;
                self.at(if m.stamp > 0.0 { m.stamp } else { self.now });
                let level = match m.level {
                    LogLevel::Debug => TextLogLevel::DEBUG,
                    LogLevel::Info => TextLogLevel::INFO,
                    LogLevel::Warn => TextLogLevel::WARN,
                    LogLevel::Error => TextLogLevel::ERROR,
                };
                self.text(level, format!("[{}] {}", m.node, m.msg));
            }
            "ik/goal" => {
                let g: PoseGoal = decode(payload, encoding)?;
                self.at(self.now);
                let [x, y, z] = g.position;
                warn_on(self.scene.log_goal(&self.rec, Point3::new(x, y, z), &format!("IK goal {}", g.id)));
                self.text(
                    TextLogLevel::INFO,
                    format!("IK goal `{}`: position [{x:.3}, {y:.3}, {z:.3}] m{}", g.id, if g.cartesian { ", cartesian" } else { "" }),
                );
            }
            "fk/goal" => {
                let g: JointGoal = decode(payload, encoding)?;
                self.at(self.now);
                let q = self.chain.order(&g.name, &g.position);
                let line = format!("FK goal `{}`: joints {:?}", g.id, g.position);
                match q.ok().and_then(|q| self.chain.fk(&q).ok()) {
                    Some(tip) => {
                        let p = tip.translation.vector;
                        warn_on(self.scene.log_goal(&self.rec, Point3::from(p), &format!("FK goal {}", g.id)));
                        self.text(TextLogLevel::INFO, format!("{line} → tip at [{:.3}, {:.3}, {:.3}] m", p.x, p.y, p.z));
                    }
                    None => self.text(TextLogLevel::INFO, line),
                }
            }
            "scene" => {
                let scene: PlanningScene = decode(payload, encoding)?;
                // Sent once a second: drawn when it changed.
                if self.obstacles.0.as_ref().is_some_and(|s| s.objects == scene.objects) {
                    return Ok(());
                }
                self.at(self.now);
                warn_on(self.scene.log_obstacles(&self.rec, &scene, &mut self.obstacles.1));
                self.obstacles.0 = Some(scene);
            }
            "plan/goal" => {
                let g: PlanGoal = decode(payload, encoding)?;
                self.at(self.now);
                let to = match g.target {
                    Some([x, y, z]) => format!("tip at [{x:.3}, {y:.3}, {z:.3}] m"),
                    None => format!("joints {:?}", g.position),
                };
                self.text(TextLogLevel::INFO, format!("plan goal `{}`: {to}", g.id));
            }
            "plan/result" => {
                let r: PlanResult = decode(payload, encoding)?;
                self.at(r.stamp);
                let level = if r.status == MotionStatus::Succeeded { TextLogLevel::INFO } else { TextLogLevel::WARN };
                self.text(level, format!("plan result `{}`: {:?}, {} waypoints: {}", r.id, r.status, r.path.len(), r.message));
            }
            "fk/result" | "ik/result" => {
                let r: MotionResult = decode(payload, encoding)?;
                self.at(r.stamp);
                let what = if topic == "fk/result" { "FK" } else { "IK" };
                let level = if r.status == MotionStatus::Succeeded { TextLogLevel::INFO } else { TextLogLevel::WARN };
                let p = r.reached.position;
                if r.status != MotionStatus::Rejected {
                    warn_on(self.scene.log_reached(
                        &self.rec,
                        Point3::new(p.x, p.y, p.z),
                        &format!("{what} {:?}", r.status).to_lowercase(),
                    ));
                }
                self.text(
                    level,
                    format!(
                        "{what} result `{}`: {:?}, error {:.2e} m, {:.2} s: {}",
                        r.id, r.status, r.position_error, r.time_to_settle, r.message
                    ),
                );
            }
            _ if ignored(topic) => {}
            _ => {
                if topic.ends_with("/state") {
                    // A controller's state: its setpoint, plotted with the joint's position.
                    let s: JointControllerState = decode(payload, encoding)?;
                    self.at(s.stamp);
                    self.scalar(&format!("joints/setpoint/{}", s.joint), s.set_point);
                } else if let Some(controller) = topic.strip_suffix("/result") {
                    // A trajectory controller's result.
                    let r: MotionResult = decode(payload, encoding)?;
                    self.at(r.stamp);
                    let level = if r.status == MotionStatus::Succeeded { TextLogLevel::INFO } else { TextLogLevel::WARN };
                    self.text(level, format!("trajectory of {controller}: {:?}: {}", r.status, r.message));
                } else if let Some(controller) = topic.strip_suffix("/step_response") {
                    let r: StepResponse = decode(payload, encoding)?;
                    self.at(r.stamp);
                    for (name, v) in [
                        ("rise_time", r.rise_time),
                        ("overshoot", r.overshoot),
                        ("settling_time", r.settling_time),
                        ("steady_state_error", r.steady_state_error),
                    ] {
                        self.scalar(&format!("step_response/{controller}/{name}"), v);
                    }
                    self.text(
                        TextLogLevel::INFO,
                        format!(
                            "step response of {controller} ({}): {:.3} → {:.3}, rise {:.3} s, overshoot {:.1} %, settling {:.3} s, steady-state error {:.2e}{}",
                            r.joint, r.from, r.to, r.rise_time, r.overshoot, r.settling_time, r.steady_state_error, if r.settled { "" } else { " (not settled)" }
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    fn joint_states(&mut self, m: &JointState) {
        self.at(m.stamp);
        for (i, name) in m.name.iter().enumerate() {
            if let Some(v) = m.position.get(i) {
                self.scalar(&format!("joints/position/{name}"), *v);
            }
            if let Some(v) = m.velocity.get(i) {
                self.scalar(&format!("joints/velocity/{name}"), *v);
            }
            if let Some(v) = m.effort.get(i) {
                self.scalar(&format!("joints/effort/{name}"), *v);
            }
        }
        let tf_alive = self.last_tf.is_some_and(|t| (m.stamp - t).abs() < TF_SILENCE);
        if !tf_alive {
            let mut q = vec![f64::NAN; self.movable.len()];
            for (name, v) in m.name.iter().zip(&m.position) {
                if let Some(&i) = self.movable.get(name) {
                    q[i] = *v;
                }
            }
            if let Ok(poses) = braco_kinematics::link_poses(self.scene.robot(), &q) {
                let poses: Vec<Option<Isometry3<f64>>> = poses.into_iter().map(Some).collect();
                warn_on(self.scene.log_link_poses(&self.rec, self.now, &poses));
            }
        }
    }

    fn tf(&mut self, m: &LinkPoses) {
        self.at(m.stamp);
        self.last_tf = Some(m.stamp);
        let (poses, unknown) = self.scene.poses_from_tf(m);
        if !unknown.is_empty() && self.bad.insert(format!("tf:{}", unknown.join(",")), 1).is_none() {
            self.text(
                TextLogLevel::WARN,
                format!("tf names links this robot does not have, or gives them bad poses: {}", unknown.join(", ")),
            );
        }
        warn_on(self.scene.log_link_poses(&self.rec, self.now, &poses));
    }

    /// What the queue dropped since the last report (by key), against what was handled.
    async fn report_dropped(&mut self, dropped: BTreeMap<String, u64>, handled: u64) {
        let total: u64 = dropped.values().sum();
        if total == 0 {
            return;
        }
        let by_key: Vec<String> = dropped.iter().map(|(k, n)| format!("{} {n}", self.namespace.relative(k).unwrap_or(k))).collect();
        let what = format!(
            "could not keep up: drew {handled} of {} messages in the last {} s; dropped {}; the recording is downsampled",
            handled + total,
            DROP_REPORT.as_secs(),
            by_key.join(", ")
        );
        tracing::warn!("logger: {}: {what}", self.namespace);
        self.text(TextLogLevel::WARN, what.clone());
        self.node.log(LogLevel::Warn, "downsampled", &what).await;
    }

    /// Reports a message that could not be used: the first one on each key, then every 100th.
    async fn bad_input(&mut self, key: &str, problem: &str) {
        let n = self.bad.entry(key.to_string()).or_insert(0);
        *n += 1;
        if *n == 1 || n.is_multiple_of(100) {
            let count = *n;
            tracing::warn!("logger: dropped a message on `{key}` ({count} so far): {problem}");
            self.text(TextLogLevel::WARN, format!("dropped a message on `{key}` ({count} so far): {problem}"));
            self.node.report_bad_input(key, &problem).await;
        }
    }
}
