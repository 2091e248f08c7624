//! The cases sent over Zenoh to the node under test, one at a time, each with its own
//! timeout; every answer judged by [`crate::judge`].
//!
//! The grader uses the session directly (no node of its own): in a classroom the teacher may
//! write a student's goals but not declare nodes in the student's namespace.

use std::{
    sync::{Arc, Mutex},
    time::{Duration, Instant},
};

use braco_kinematics::Chain;
use braco_msgs::{topics, Format, JointGoal, JointState, MotionResult, Namespace, PoseGoal};
use braco_runtime::{Listener, Publisher};
use tokio::sync::mpsc;
use zenoh::Session;

use crate::{
    cases::{self, Goal},
    judge::{self, Outcome, Tolerance},
    report::{Graded, Report},
    Kind,
};

/// What to grade and how.
#[derive(Debug, Clone)]
pub struct Options {
    pub kind: Kind,
    /// The robot's full namespace (`arm_model`, `lab/alice/arm_model`).
    pub namespace: Namespace,
    /// The robot, as the report names it.
    pub robot: String,
    pub cases: usize,
    pub seed: u64,
    /// s of wall-clock time each case may take.
    pub timeout: f64,
    /// s to wait for the node and the arm before the first case.
    pub startup: f64,
    /// %, the passing score.
    pub passing: f64,
    /// After this many cases in a row with no answer, the rest are not sent.
    pub give_up_after: usize,
    /// Where results are listened for besides `P/<kind>/result`: `<kind>/result` in every
    /// namespace under this one (a classroom's student, `lab/alice/**/fk/result`), or
    /// anywhere (`**/fk/result`) when `None`. One there is from a node that ignores its
    /// namespace.
    pub results_under: Option<Namespace>,
    pub tolerance: Tolerance,
    /// The position controller of each chain joint, root to tip (`P/<controller>/command`):
    /// the Jacobian grader records a node's commands there. Empty for FK and IK.
    pub controllers: Vec<String>,
    /// The trajectory controller of the chain's joints, which carries a student's trajectory
    /// out (the trajectory grader); none: trajectories are judged as samples only.
    pub trajectory_controller: Option<String>,
    /// s of simulated time ahead of the arm's latest joint state that a trajectory carried out
    /// is stamped to start: the command must reach the controller before then, or the
    /// controller starts it part-way through and the arm cannot follow. 0.2 on the grader's
    /// own arm (in lockstep, a step waits for the controllers); more on a student's arm, which
    /// runs in real time across the router while the grader hears its state late.
    pub lead: f64,
    /// The arm's collision model (the planning grader: its cases, braco's plans, the exact
    /// check of a student's path).
    pub collision_model: Option<Arc<braco_planning::CollisionModel>>,
}

/// Why grading could not start.
#[derive(Debug, thiserror::Error)]
pub enum GradeError {
    #[error("nothing subscribes to {key} after {waited} s: is the node running, in namespace `{namespace}`?")]
    NoNode { key: String, namespace: String, waited: f64 },
    #[error("no {key} after {waited} s: is the arm running (`braco launch --without kinematics`)?")]
    NoArm { key: String, waited: f64 },
    #[error("the node under test stopped before the first case: {0}")]
    NodeExited(String),
    #[error("the Jacobian grader follows a line by the commands to each joint's position controller: the robot has {controllers} for {joints} joints (a built-in robot, or one whose controller file gives each joint one)")]
    NoControllers { controllers: usize, joints: usize },
    #[error("the planning grader needs the arm's collision model: {0}")]
    NoCollisionModel(String),
    #[error("the kinematics node did not take the case's scene ({0}): is braco's kinematics node running beside yours (`braco launch`)?")]
    Scene(String),
    #[error(transparent)]
    Zenoh(#[from] braco_runtime::Error),
    #[error(transparent)]
    Name(#[from] braco_msgs::NameError),
}

/// The results of `options.kind` heard on `expected` (garbage there too) and, as the wrong
/// namespace, anywhere else under `options.results_under`: the listener, and what it hears.
async fn results(session: &Session, options: &Options, expected: &str) -> Result<(Listener, mpsc::Receiver<Heard>), GradeError> {
    let result_topic = options.kind.result_topic();
    let everywhere = match &options.results_under {
        Some(under) => result_topic.anywhere_under(under),
        None => result_topic.anywhere(),
    };
    let (tx, heard) = mpsc::channel::<Heard>(256);
    let expected = expected.to_string();
    let listener = Listener::on(session, everywhere, move |key, r: Result<MotionResult, _>| {
        let h = match r {
            Ok(r) => Heard::Result(Box::new(r), key.to_string()),
            Err(e) if key == expected => Heard::Garbage(e.to_string()),
            Err(_) => return,
        };
        // A full queue (256 answers not yet read) drops the newest: the grader waits for
        // one id at a time, and a case without its answer is judged as unanswered.
        if tx.try_send(h).is_err() {
            tracing::warn!("grader: more than 256 answers unread; one on {key} was dropped");
        }
    })
    .await?;
    Ok((listener, heard))
}

/// Something on a result key.
enum Heard {
    Result(Box<MotionResult>, String),
    Garbage(String),
}

/// Grades the node at `options.namespace`. `exited`: whether the node under test has
/// stopped, and how (None when it is not this process's child, or still runs). `progress`
/// sees each case as it is judged.
pub async fn grade(
    session: &Session,
    chain: &Chain,
    options: &Options,
    exited: &(dyn Fn() -> Option<String> + Sync),
    progress: &(dyn Fn(&Graded) + Sync),
) -> Result<Report, GradeError> {
    match options.kind {
        Kind::Jacobian => return grade_jacobian(session, chain, options, exited, progress).await,
        Kind::Trajectory => return grade_trajectory(session, chain, options, exited, progress).await,
        Kind::Planning => return grade_planning(session, chain, options, exited, progress).await,
        Kind::Fk | Kind::Ik => {}
    }
    let ns = &options.namespace;
    let result_topic = options.kind.result_topic();
    let (goal_key, result_key, states_key) = (options.kind.goal_key(ns), result_topic.key(ns), topics::JOINT_STATES.key(ns));
    let run_started = Instant::now();

    let joints: Arc<Mutex<Option<JointState>>> = Arc::default();
    let j = joints.clone();
    let _states = Listener::on(session, states_key.clone(), move |_, m: Result<JointState, _>| {
        if let (Ok(m), Ok(mut j)) = (m, j.lock()) {
            *j = Some(m);
        }
    })
    .await?;
    let (_results, mut heard) = results(session, options, &result_key).await?;
    // Goals go as JSON, what a student's script reads without braco's codec: joints for an
    // FK node, a position for an IK node, on the kind's goal key.
    let joint_goals = Publisher::<JointGoal>::on(session, goal_key.clone(), Format::Json).await?;
    let pose_goals = Publisher::<PoseGoal>::on(session, goal_key.clone(), Format::Json).await?;

    // The node and the arm, before the first case.
    wait_until_ready(options, exited, Duration::from_millis(50), async || {
        let matching = joint_goals.has_subscribers().await;
        let arm = joints.lock().map(|j| j.is_some()).unwrap_or(false);
        node_and_arm(options, matching, arm, &goal_key, &states_key)
    })
    .await?;

    let cases = cases::generate(chain, options.kind, options.cases, options.seed);
    let mut run = Run::new(options, cases.len(), run_started);
    for (i, case) in cases.into_iter().enumerate() {
        let id = format!("grade-{}-{}-{}", options.seed, i + 1, case.id);
        let start = joints
            .lock()
            .ok()
            .and_then(|j| j.clone())
            .and_then(|s| chain.state_of(&s.name, &s.position).ok())
            .unwrap_or_else(|| chain.mid_limits());
        let began = Instant::now();
        let outcome = if let Some(not_run) = run.stopped() {
            Outcome::NotRun { reason: not_run.text }
        } else {
            while heard.try_recv().is_ok() {}
            match &case.goal {
                Goal::Joints(q) => {
                    joint_goals.put(&JointGoal { id: id.clone(), name: chain.joint_names(), position: q.clone(), duration: None }).await?
                }
                Goal::Position(p) => pose_goals.put(&PoseGoal { id: id.clone(), position: *p, ..Default::default() }).await?,
                // Only the Jacobian's and the trajectory's cases have these.
                Goal::Jacobian(_) | Goal::Line { .. } | Goal::Trajectory(_) | Goal::Plan { .. } => {}
            }
            wait_for(&mut heard, &id, Duration::from_secs_f64(options.timeout), exited).await
        };
        let mut own = Duration::ZERO;
        let findings = timed(&mut own, || judge::judge(chain, &case, &start, &outcome, &result_key, &options.tolerance));
        run.judged(i, case, findings, began, own, Vec::new(), exited, progress);
    }
    Ok(run.report())
}

/// The result with `id`, from any key; garbage on the result key counts if nothing better comes.
async fn wait_for(heard: &mut mpsc::Receiver<Heard>, id: &str, timeout: Duration, exited: &(dyn Fn() -> Option<String> + Sync)) -> Outcome {
    let deadline = tokio::time::Instant::now() + timeout;
    let mut garbage = None;
    loop {
        let tick = tokio::time::Instant::now() + Duration::from_millis(200);
        match tokio::time::timeout_at(tick.min(deadline), heard.recv()).await {
            Ok(Some(Heard::Result(r, key))) if r.id == id => return Outcome::Answered { result: r, key },
            Ok(Some(Heard::Result(..))) => {}
            Ok(Some(Heard::Garbage(reason))) => garbage = Some(reason),
            Ok(None) => return Outcome::NoAnswer { waited: timeout.as_secs_f64() },
            Err(_) if tokio::time::Instant::now() >= deadline => {
                return match garbage {
                    Some(reason) => Outcome::Garbage { reason },
                    None => Outcome::NoAnswer { waited: timeout.as_secs_f64() },
                }
            }
            Err(_) => {
                if let Some(why) = exited() {
                    return Outcome::NotRun { reason: format!("the node stopped during this case: {why}") };
                }
            }
        }
    }
}

/// `f()`, and the time it took added to `own`: the grader's own work on a case.
fn timed<T>(own: &mut Duration, f: impl FnOnce() -> T) -> T {
    let began = Instant::now();
    let out = f();
    *own += began.elapsed();
    out
}

/// rad/s: how still the arm is, once a line's result came, for the path to end.
const AT_REST: f64 = 5e-3;
/// s of simulated time the path is still recorded after a line's result, for the arm to come to rest.
const SETTLE_AFTER: f64 = 2.0;

/// The joints the grader hears, in chain order, and the path of the line case running.
#[derive(Default)]
struct Watched {
    latest: Option<(f64, Vec<f64>, Vec<f64>)>,
    /// While a line runs: the arm's joints at each state ...
    path: Option<crate::jacobian::Path>,
    /// ... and the node's joint commands in force then (once every joint has one).
    commanded: crate::jacobian::Path,
    /// The latest command to each joint's controller during the line ...
    commands: Vec<Option<f64>>,
    /// ... and how many each has had.
    counts: Vec<usize>,
}

impl Watched {
    /// The node's joint commands as one whole batch: every joint has one, and all as many (a
    /// state heard while the node is part way through sending a batch would mix two).
    fn whole_batch(&self) -> Option<Vec<f64>> {
        if self.counts.windows(2).any(|w| w[0] != w[1]) {
            return None;
        }
        self.commands.iter().copied().collect()
    }

    /// A line's recording from its start: no path, no commands.
    fn start_line(&mut self, dof: usize) {
        self.path = Some(Vec::new());
        self.commanded.clear();
        self.commands = vec![None; dof];
        self.counts = vec![0; dof];
    }
}

/// The arm's `joint_states` into `watched`, in the chain's joint order: the latest (stamp,
/// positions, velocities, zeros when the message has none), and, while a path is recorded,
/// each state and the commands in force then (once every joint has one, a whole batch).
async fn watch_joint_states(session: &Session, key: &str, chain: &Chain, watched: &Arc<Mutex<Watched>>) -> Result<Listener, GradeError> {
    let w = watched.clone();
    let order = chain.joint_names();
    Ok(Listener::on(session, key.to_string(), move |_, m: Result<JointState, _>| {
        let Ok(m) = m else { return };
        let pick = |values: &[f64]| -> Option<Vec<f64>> {
            order.iter().map(|n| m.name.iter().position(|x| x == n).and_then(|i| values.get(i).copied())).collect()
        };
        let (Some(q), v) = (pick(&m.position), pick(&m.velocity)) else { return };
        if let Ok(mut w) = w.lock() {
            if let Some(path) = &mut w.path {
                path.push((m.stamp, q.clone()));
                if !w.commands.is_empty() {
                    if let Some(c) = w.whole_batch() {
                        w.commanded.push((m.stamp, c));
                    }
                }
            }
            w.latest = Some((m.stamp, q.clone(), v.unwrap_or_else(|| vec![0.0; q.len()])));
        }
    })
    .await?)
}

/// Why a runner is not ready yet: no node (nothing answers on `node_key`), or no arm (no
/// joint states on `states_key`); `None` when both are there.
fn node_and_arm(options: &Options, node_up: bool, arm_up: bool, node_key: &str, states_key: &str) -> Option<GradeError> {
    match (node_up, arm_up) {
        (true, true) => None,
        (true, false) => Some(GradeError::NoArm { key: states_key.to_string(), waited: options.startup }),
        (false, _) => {
            Some(GradeError::NoNode { key: node_key.to_string(), namespace: options.namespace.to_string(), waited: options.startup })
        }
    }
}

/// Polls `not_ready` every `every` until it answers `None` (the node and the arm are there),
/// the node exits, or `options.startup` passes: then its last answer is the error.
async fn wait_until_ready(
    options: &Options,
    exited: &(dyn Fn() -> Option<String> + Sync),
    every: Duration,
    mut not_ready: impl AsyncFnMut() -> Option<GradeError>,
) -> Result<(), GradeError> {
    let deadline = Instant::now() + Duration::from_secs_f64(options.startup);
    loop {
        if let Some(why) = exited() {
            return Err(GradeError::NodeExited(why));
        }
        match not_ready().await {
            None => return Ok(()),
            Some(e) if Instant::now() > deadline => return Err(e),
            Some(_) => tokio::time::sleep(every).await,
        }
    }
}

/// The Jacobian assignment: `P/jacobian/compute` at each pose case, `P/velocity/goal` for
/// each line, the arm's path recorded from `P/joint_states` (see [`crate::jacobian`]).
async fn grade_jacobian(
    session: &Session,
    chain: &Chain,
    options: &Options,
    exited: &(dyn Fn() -> Option<String> + Sync),
    progress: &(dyn Fn(&Graded) + Sync),
) -> Result<Report, GradeError> {
    use braco_msgs::{services::JACOBIAN_COMPUTE, Float64, VelocityGoal};

    let ns = &options.namespace;
    if options.controllers.len() != chain.dof() {
        return Err(GradeError::NoControllers { controllers: options.controllers.len(), joints: chain.dof() });
    }
    let result_topic = options.kind.result_topic();
    let (goal_key, result_key, states_key) = (options.kind.goal_key(ns), result_topic.key(ns), topics::JOINT_STATES.key(ns));
    let run_started = Instant::now();
    let watched: Arc<Mutex<Watched>> = Arc::default();
    let names = chain.joint_names();
    let _states = watch_joint_states(session, &states_key, chain, &watched).await?;
    let (_results, mut heard) = results(session, options, &result_key).await?;
    let goals = Publisher::<VelocityGoal>::on(session, goal_key.clone(), Format::Json).await?;
    // braco's kinematics node puts the arm at each line's start.
    let fk_key = topics::FK_GOAL.key(ns);
    let fk_goals = Publisher::<JointGoal>::on(session, fk_key.clone(), Format::Json).await?;
    let (start_tx, mut start_results) = mpsc::channel::<MotionResult>(16);
    let _starts = Listener::on(session, topics::FK_RESULT.key(ns), move |_, r: Result<MotionResult, _>| {
        if let Ok(r) = r {
            let _full = start_tx.try_send(r).is_err();
        }
    })
    .await?;
    let mut _heard_commands = Vec::new();
    for (i, c) in options.controllers.iter().enumerate() {
        let key = topics::controller_command(c)?.key(ns);
        // The node's commands while a line runs.
        let w = watched.clone();
        _heard_commands.push(
            Listener::on(session, key, move |_, m: Result<Float64, _>| {
                if let (Ok(m), Ok(mut w)) = (m, w.lock()) {
                    if w.path.is_some() {
                        let w = &mut *w;
                        if let (Some(slot), Some(count)) = (w.commands.get_mut(i), w.counts.get_mut(i)) {
                            (*slot, *count) = (Some(m.data), *count + 1);
                        }
                    }
                }
            })
            .await?,
        );
    }
    let jacobian = braco_runtime::Client::on(session, &JACOBIAN_COMPUTE, ns, Format::Json);

    let latest = || watched.lock().ok().and_then(|w| w.latest.clone());
    wait_until_ready(options, exited, Duration::from_millis(50), async || {
        let matching = goals.has_subscribers().await;
        node_and_arm(options, matching, latest().is_some(), &goal_key, &states_key)
    })
    .await?;

    let floor = crate::jacobian::floor(chain);
    let tol = crate::jacobian::Tolerance::default();
    let cases = crate::jacobian::cases(chain, options.cases, options.seed);
    let timeout = Duration::from_secs_f64(options.timeout);
    let mut run = Run::new(options, cases.len(), run_started);
    for (i, case) in cases.into_iter().enumerate() {
        let id = format!("grade-{}-{}-{}", options.seed, i + 1, case.id);
        let began = Instant::now();
        let mut own = Duration::ZERO;
        let findings = if let Some(not_run) = run.stopped() {
            vec![not_run]
        } else {
            match &case.goal {
                Goal::Jacobian(q) => {
                    let request = JointGoal { id: id.clone(), name: names.clone(), position: q.clone(), duration: None };
                    match jacobian.call(&request, timeout).await {
                        Ok(answer) => timed(&mut own, || crate::jacobian::judge_jacobian(chain, q, &answer, &tol)),
                        Err(braco_runtime::Error::Timeout { seconds, .. }) => vec![crate::judge::Finding {
                            problem: crate::judge::Problem::NoAnswer,
                            text: format!("no answer on {} within {seconds:.1} s", jacobian.key()),
                        }],
                        Err(e) => vec![crate::judge::Finding { problem: crate::judge::Problem::Garbage, text: e.to_string() }],
                    }
                }
                Goal::Line { start, linear, duration } => {
                    // The arm at the line's start, by braco's kinematics node (`fk/goal`).
                    let to_start = format!("{id}-start");
                    while start_results.try_recv().is_ok() {}
                    fk_goals.put(&JointGoal { id: to_start.clone(), name: names.clone(), position: start.clone(), duration: None }).await?;
                    let at_start = loop {
                        match tokio::time::timeout(timeout.saturating_sub(began.elapsed()), start_results.recv()).await {
                            Ok(Some(r)) if r.id == to_start => break r.status == braco_msgs::MotionStatus::Succeeded,
                            Ok(Some(_)) => {}
                            Ok(None) | Err(_) => break false,
                        }
                    };
                    if !at_start {
                        vec![crate::judge::Finding {
                            problem: crate::judge::Problem::NotThere,
                            text: format!(
                                "the grader could not put the arm at the line's start within {:.0} s (its controllers)",
                                options.timeout
                            ),
                        }]
                    } else {
                        while heard.try_recv().is_ok() {}
                        if let Ok(mut w) = watched.lock() {
                            w.start_line(chain.dof());
                        }
                        goals.put(&VelocityGoal { id: id.clone(), linear: *linear, duration: *duration }).await?;
                        let outcome = wait_for(&mut heard, &id, timeout + Duration::from_secs_f64(*duration), exited).await;
                        // The arm comes to rest (or SETTLE_AFTER s of simulated time pass).
                        let ended = latest().map_or(0.0, |(t, ..)| t);
                        let rest_by = Instant::now() + timeout;
                        while let Some((t, _, v)) = latest() {
                            if t - ended >= SETTLE_AFTER || v.iter().all(|w| w.abs() <= AT_REST) || Instant::now() > rest_by {
                                break;
                            }
                            tokio::time::sleep(Duration::from_millis(20)).await;
                        }
                        let (path, sent) = watched
                            .lock()
                            .ok()
                            .map(|mut w| {
                                // The commands last sent count even if no state came after them
                                // (a slow node's last batch, sent while the arm stood still).
                                let mut sent = std::mem::take(&mut w.commanded);
                                if let (Some(c), Some((t, ..))) = (w.whole_batch(), &w.latest) {
                                    if sent.last().is_none_or(|(_, last)| *last != c) {
                                        sent.push((*t, c));
                                    }
                                }
                                (w.path.take().unwrap_or_default(), sent)
                            })
                            .unwrap_or_default();
                        match &outcome {
                            Outcome::Answered { result, key } => {
                                let mut f =
                                    timed(&mut own, || crate::jacobian::judge_line(chain, &case, result, &path, &sent, floor, &tol));
                                if key != &result_key {
                                    f.insert(
                                        0,
                                        crate::judge::Finding {
                                            problem: crate::judge::Problem::WrongNamespace,
                                            text: format!("answered on {key}, not on {result_key}: use the namespace you are given"),
                                        },
                                    );
                                }
                                f
                            }
                            other => timed(&mut own, || judge::judge(chain, &case, start, other, &result_key, &options.tolerance)),
                        }
                    }
                }
                Goal::Joints(_) | Goal::Position(_) | Goal::Trajectory(_) | Goal::Plan { .. } => Vec::new(),
            }
        };
        run.judged(i, case, findings, began, own, Vec::new(), exited, progress);
    }
    Ok(run.report())
}

/// s the trajectory controller gets to put the arm at a trajectory's start, per rad of the
/// largest joint travel (at least 2 s): well under the cases' velocity limits.
const TO_START_PER_RAD: f64 = 4.0;
/// rad: an arm this near a trajectory's start (the joints' largest distance) is where the case
/// before left it (each case starts where the one before ends), off by that case's tracking
/// error: it is put there by a cubic no faster than [`SETTLE_ACCELERATION`] allows, not by a
/// 2 s move.
const AT_START: f64 = 0.02;
/// rad/s²: the largest acceleration of the cubic that takes up an arm within [`AT_START`] of
/// the start (a cubic over d in T s peaks at 6 d / T²): 0.11 s for 1 mrad, 0.49 s for 0.02 rad.
const SETTLE_ACCELERATION: f64 = 0.5;

/// s the trajectory controller gets to put the arm at a trajectory's start, `travel` rad away
/// (the joints' largest distance).
fn to_start_time(travel: f64) -> f64 {
    if travel < AT_START {
        (6.0 * travel / SETTLE_ACCELERATION).sqrt().max(0.1)
    } else {
        (TO_START_PER_RAD * travel).max(2.0)
    }
}

/// The trajectory assignment: `P/trajectory/compute` for each case, the samples judged
/// ([`crate::trajectory`]), then carried out by the robot's trajectory controller while the
/// joints are recorded.
async fn grade_trajectory(
    session: &Session,
    chain: &Chain,
    options: &Options,
    exited: &(dyn Fn() -> Option<String> + Sync),
    progress: &(dyn Fn(&Graded) + Sync),
) -> Result<Report, GradeError> {
    use crate::judge::{Finding, Problem};
    use braco_msgs::{services::TRAJECTORY_COMPUTE, JointTrajectory, JointTrajectoryPoint, TrajectoryGoal};

    let ns = &options.namespace;
    let run_started = Instant::now();
    let states_key = topics::JOINT_STATES.key(ns);
    let watched: Arc<Mutex<Watched>> = Arc::default();
    let _states = watch_joint_states(session, &states_key, chain, &watched).await?;
    let latest = || watched.lock().ok().and_then(|w| w.latest.clone());
    let compute = braco_runtime::Client::on(session, &TRAJECTORY_COMPUTE, ns, Format::Json);
    // The trajectory controller: its command and its results.
    let controller = match &options.trajectory_controller {
        Some(name) => {
            let command = Publisher::<JointTrajectory>::on(session, topics::trajectory_command(name)?.key(ns), Format::Json).await?;
            let (tx, rx) = mpsc::channel::<MotionResult>(16);
            let listener = Listener::on(session, topics::trajectory_result(name)?.key(ns), move |_, r: Result<MotionResult, _>| {
                if let Ok(r) = r {
                    let _full = tx.try_send(r).is_err();
                }
            })
            .await?;
            Some((name.clone(), command, tokio::sync::Mutex::new(rx), listener))
        }
        None => None,
    };

    // The node (its queryable answers) and the arm, before the first case.
    let probe = TrajectoryGoal { profile: "probe".into(), ..Default::default() };
    wait_until_ready(options, exited, Duration::from_millis(100), async || {
        // Any answer (an error reply included) says the node is there.
        let node_up = !matches!(compute.call(&probe, Duration::from_millis(500)).await, Err(braco_runtime::Error::Timeout { .. }));
        node_and_arm(options, node_up, latest().is_some(), compute.key(), &states_key)
    })
    .await?;

    let timeout = Duration::from_secs_f64(options.timeout);
    let names = chain.joint_names();
    let cases = crate::trajectory::cases(chain, options.cases, options.seed);
    let mut run = Run::new(options, cases.len(), run_started);
    for (i, case) in cases.into_iter().enumerate() {
        let began = Instant::now();
        let mut own = Duration::ZERO;
        let Goal::Trajectory(goal) = &case.goal else { continue };
        let goal = TrajectoryGoal { id: format!("grade-{}-{}-{}", options.seed, i + 1, case.id), ..goal.clone() };
        let findings: Vec<Finding> = if let Some(not_run) = run.stopped() {
            vec![not_run]
        } else {
            match compute.call(&goal, timeout).await {
                Err(braco_runtime::Error::Timeout { seconds, .. }) => {
                    vec![Finding { problem: Problem::NoAnswer, text: format!("no answer on {} within {seconds:.1} s", compute.key()) }]
                }
                Err(braco_runtime::Error::Service { message, .. }) if message.to_lowercase().contains("not implemented") => {
                    vec![Finding { problem: Problem::NotImplemented, text: message }]
                }
                Err(braco_runtime::Error::Service { message, .. }) => {
                    vec![Finding { problem: Problem::RefusedReachable, text: format!("refused: \"{message}\"") }]
                }
                Err(e) => vec![Finding { problem: Problem::Garbage, text: e.to_string() }],
                Ok(answer) => {
                    let mut f = timed(&mut own, || crate::trajectory::judge_samples(chain, &goal, &answer));
                    // Only a trajectory whose samples are right goes to the arm: a jump in one
                    // would be a jolt to a real arm's joints.
                    if let (true, Some((name, command, results, _))) = (f.is_empty(), &controller) {
                        let mut results = results.lock().await;
                        // The arm at the start, by the controller itself.
                        let here = latest().map(|(_, q, _)| q).unwrap_or_default();
                        let travel = here.iter().zip(&goal.via[0]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                        let to_start = JointTrajectory {
                            stamp: 0.0,
                            joint_names: names.clone(),
                            points: vec![JointTrajectoryPoint {
                                positions: goal.via[0].clone(),
                                velocities: vec![0.0; chain.dof()],
                                time_from_start: to_start_time(travel),
                                ..Default::default()
                            }],
                        };
                        while results.try_recv().is_ok() {}
                        command.put(&to_start).await?;
                        let started =
                            tokio::time::timeout(timeout + Duration::from_secs_f64(to_start.points[0].time_from_start), results.recv())
                                .await;
                        // Then the student's samples, from a stamp just ahead (the controller starts there).
                        let start = latest().map_or(0.0, |(t, ..)| t) + options.lead;
                        if let Ok(mut w) = watched.lock() {
                            w.path = Some(Vec::new());
                        }
                        let mut carried = answer.clone();
                        carried.stamp = start;
                        carried.joint_names = names.clone();
                        // The controller starts from where the arm is (the trajectory's t = 0 sample).
                        carried.points.retain(|p| p.time_from_start > 0.0);
                        command.put(&carried).await?;
                        let end = answer.points.last().map_or(0.0, |p| p.time_from_start);
                        let result = tokio::time::timeout(timeout + Duration::from_secs_f64(end), results.recv()).await;
                        let path: crate::jacobian::Path = watched
                            .lock()
                            .ok()
                            .and_then(|mut w| w.path.take())
                            .unwrap_or_default()
                            .into_iter()
                            .filter(|(t, _)| *t >= start)
                            .map(|(t, q)| (t - start, q))
                            .collect();
                        let status = match (&started, &result) {
                            (Ok(Some(s)), _) if s.status != braco_msgs::MotionStatus::Succeeded => {
                                format!("{} (putting the arm at the start: {})", braco_msgs::registry::serde_name(s.status), s.message)
                            }
                            (_, Ok(Some(r))) if r.message.is_empty() => braco_msgs::registry::serde_name(r.status),
                            (_, Ok(Some(r))) => format!("{}: {}", braco_msgs::registry::serde_name(r.status), r.message),
                            _ => "no result".to_string(),
                        };
                        let error = timed(&mut own, || crate::trajectory::tracking_error(&answer, &path));
                        f.extend(crate::trajectory::judge_tracking(error, name, &status));
                    }
                    f
                }
            }
        };
        run.judged(i, case, findings, began, own, Vec::new(), exited, progress);
    }
    Ok(run.report())
}

/// The planning assignment: each case's scene given to the arm's kinematics node (which
/// the student's planner asks `P/collision/check`), the student's `P/planner/plan` called,
/// its path judged on the exact geometry beside braco's own plan ([`crate::planning`]).
async fn grade_planning(
    session: &Session,
    chain: &Chain,
    options: &Options,
    exited: &(dyn Fn() -> Option<String> + Sync),
    progress: &(dyn Fn(&Graded) + Sync),
) -> Result<Report, GradeError> {
    use crate::judge::{Finding, Problem};
    use braco_msgs::{
        services::{PLANNER_PLAN, SCENE_ADD, SCENE_REMOVE},
        PlanGoal, PlanResult, PlanningScene, Pose, SceneObject,
    };

    let ns = &options.namespace;
    let model = options.collision_model.clone().ok_or_else(|| GradeError::NoCollisionModel("none was given".into()))?;
    let run_started = Instant::now();
    let planner = braco_runtime::Client::on(session, &PLANNER_PLAN, ns, Format::Json);
    let add = braco_runtime::Client::<SceneObject, PlanningScene>::on(session, &SCENE_ADD, ns, Format::Json);
    let remove = braco_runtime::Client::<SceneObject, PlanningScene>::on(session, &SCENE_REMOVE, ns, Format::Json);
    // An empty goal: refused by any planner, and answered.
    let probe = PlanGoal { id: "probe".into(), ..Default::default() };
    wait_until_ready(options, exited, Duration::from_millis(100), async || {
        let node_up = !matches!(planner.call(&probe, Duration::from_millis(500)).await, Err(braco_runtime::Error::Timeout { .. }));
        // The kinematics node answers a removal of nothing with an error: it is there.
        let gone = SceneObject { name: crate::planning::OBSTACLE.into(), ..Default::default() };
        let world_up = !matches!(remove.call(&gone, Duration::from_millis(500)).await, Err(braco_runtime::Error::Timeout { .. }));
        let key = if node_up { remove.key() } else { planner.key() };
        (!(node_up && world_up)).then(|| GradeError::NoNode {
            key: key.to_string(),
            namespace: options.namespace.to_string(),
            waited: options.startup,
        })
    })
    .await?;
    let timeout = Duration::from_secs_f64(options.timeout);
    let cases = crate::planning::cases(chain, &model, options.cases, options.seed);
    let mut run = Run::new(options, cases.len(), run_started);
    for (i, case) in cases.into_iter().enumerate() {
        let began = Instant::now();
        let mut own = Duration::ZERO;
        let Goal::Plan { start, goal, obstacle } = &case.goal else { continue };
        let mut measures = Vec::new();
        let findings: Vec<Finding> = if let Some(not_run) = run.stopped() {
            vec![not_run]
        } else {
            // The case's scene on the kinematics node: its box, or none.
            let gone = SceneObject { name: crate::planning::OBSTACLE.into(), ..Default::default() };
            let _none_there = remove.call(&gone, timeout).await;
            if let Some(o) = obstacle {
                let object = SceneObject {
                    name: crate::planning::OBSTACLE.into(),
                    shape: "box".into(),
                    size: vec![o.size; 3],
                    pose: Pose {
                        position: braco_msgs::Point { x: o.center[0], y: o.center[1], z: o.center[2] },
                        orientation: braco_msgs::Quaternion { w: 1.0, ..Default::default() },
                    },
                    mesh: String::new(),
                };
                add.call(&object, timeout).await.map_err(|e| GradeError::Scene(e.to_string()))?;
            }
            let request = PlanGoal {
                id: format!("grade-{}-{}-{}", options.seed, i + 1, case.id),
                name: chain.joint_names(),
                position: goal.clone(),
                start: start.clone(),
                seed: options.seed,
                ..Default::default()
            };
            match planner.call(&request, timeout).await {
                Err(braco_runtime::Error::Timeout { seconds, .. }) => {
                    vec![Finding { problem: Problem::NoAnswer, text: format!("no answer on {} within {seconds:.1} s", planner.key()) }]
                }
                Err(braco_runtime::Error::Service { message, .. }) if message.to_lowercase().contains("not implemented") => {
                    vec![Finding { problem: Problem::NotImplemented, text: message }]
                }
                Err(e) => vec![Finding { problem: Problem::Garbage, text: e.to_string() }],
                Ok(result) => {
                    let result: PlanResult = result;
                    if result.status == braco_msgs::MotionStatus::Succeeded {
                        measures = timed(&mut own, || crate::planning::measures(&model, &case, &result));
                    }
                    timed(&mut own, || crate::planning::judge_path(chain, &model, &case, &result))
                }
            }
        };
        run.judged(i, case, findings, began, own, measures, exited, progress);
    }
    Ok(run.report())
}

/// A grading run's cases as they are judged: when to stop sending (the node gone, or silent
/// for [`Options::give_up_after`] cases), and the report at the end.
struct Run<'o> {
    options: &'o Options,
    graded: Vec<Graded>,
    silent: usize,
    stopped: Option<String>,
    began: Instant,
}

impl<'o> Run<'o> {
    /// `began`: when the run started (its report's time counts from there).
    fn new(options: &'o Options, cases: usize, began: Instant) -> Self {
        Run { options, graded: Vec::with_capacity(cases), silent: 0, stopped: None, began }
    }

    /// Once the node has stopped or gone silent: the finding of every case left (not sent).
    fn stopped(&self) -> Option<crate::judge::Finding> {
        self.stopped.as_ref().map(|why| crate::judge::Finding { problem: crate::judge::Problem::NotRun, text: why.clone() })
    }

    /// Case `i` judged: kept, shown, and whether the node is still there checked.
    #[allow(clippy::too_many_arguments)] // the case and how long it took, as the report keeps them
    fn judged(
        &mut self,
        i: usize,
        case: crate::cases::Case,
        findings: Vec<crate::judge::Finding>,
        began: Instant,
        own: Duration,
        measures: Vec<(String, f64)>,
        exited: &(dyn Fn() -> Option<String> + Sync),
        progress: &(dyn Fn(&Graded) + Sync),
    ) {
        use crate::judge::Problem;
        let unanswered = findings.iter().any(|f| matches!(f.problem, Problem::NoAnswer | Problem::Garbage));
        self.silent = if unanswered { self.silent + 1 } else { 0 };
        if self.stopped.is_none() {
            if let Some(why) = exited() {
                self.stopped = Some(format!("the node stopped at case {} ({}): {why}", i + 1, case.id));
            } else if self.silent >= self.options.give_up_after {
                self.stopped = Some(format!("the node stopped answering: {} cases in a row without an answer", self.silent));
            }
        }
        let g = Graded {
            passed: findings.is_empty(),
            findings,
            case,
            time: began.elapsed().as_secs_f64(),
            grader_time: own.as_secs_f64(),
            measures,
        };
        progress(&g);
        self.graded.push(g);
    }

    fn report(self) -> Report {
        let o = self.options;
        Report {
            kind: o.kind,
            robot: o.robot.clone(),
            namespace: o.namespace.to_string(),
            seed: o.seed,
            passing: o.passing,
            cases: self.graded,
            time: self.began.elapsed().as_secs_f64(),
        }
    }
}
