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
    #[error(transparent)]
    Zenoh(#[from] braco_runtime::Error),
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
    let everywhere = match &options.results_under {
        Some(under) => result_topic.anywhere_under(under),
        None => result_topic.anywhere(),
    };
    let (tx, mut heard) = mpsc::channel::<Heard>(256);
    let expected = result_key.clone();
    let _results = Listener::on(session, everywhere, move |key, r: Result<MotionResult, _>| {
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
    // Goals go as JSON, what a student's script reads without braco's codec: joints for an
    // FK node, a position for an IK node, on the kind's goal key.
    let joint_goals = Publisher::<JointGoal>::on(session, goal_key.clone(), Format::Json).await?;
    let pose_goals = Publisher::<PoseGoal>::on(session, goal_key.clone(), Format::Json).await?;

    // The node and the arm, before the first case.
    let deadline = Instant::now() + Duration::from_secs_f64(options.startup);
    loop {
        if let Some(why) = exited() {
            return Err(GradeError::NodeExited(why));
        }
        let matching = joint_goals.has_subscribers().await;
        let arm = joints.lock().map(|j| j.is_some()).unwrap_or(false);
        if matching && arm {
            break;
        }
        if Instant::now() > deadline {
            return Err(if matching {
                GradeError::NoArm { key: states_key, waited: options.startup }
            } else {
                GradeError::NoNode { key: goal_key, namespace: ns.to_string(), waited: options.startup }
            });
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }

    let cases = cases::generate(chain, options.kind, options.cases, options.seed);
    let mut graded = Vec::with_capacity(cases.len());
    let mut silent = 0;
    let mut stopped: Option<String> = None;
    for (i, case) in cases.into_iter().enumerate() {
        let id = format!("grade-{}-{}-{}", options.seed, i + 1, case.id);
        let start = joints
            .lock()
            .ok()
            .and_then(|j| j.clone())
            .and_then(|s| chain.state_of(&s.name, &s.position).ok())
            .unwrap_or_else(|| chain.mid_limits());
        let began = Instant::now();
        let outcome = if let Some(why) = &stopped {
            Outcome::NotRun { reason: why.clone() }
        } else {
            while heard.try_recv().is_ok() {}
            match &case.goal {
                Goal::Joints(q) => {
                    joint_goals.put(&JointGoal { id: id.clone(), name: chain.joint_names(), position: q.clone(), duration: None }).await?
                }
                Goal::Position(p) => pose_goals.put(&PoseGoal { id: id.clone(), position: *p, ..Default::default() }).await?,
            }
            wait_for(&mut heard, &id, Duration::from_secs_f64(options.timeout), exited).await
        };
        match &outcome {
            Outcome::NoAnswer { .. } | Outcome::Garbage { .. } => silent += 1,
            _ => silent = 0,
        }
        if stopped.is_none() {
            if let Some(why) = exited() {
                stopped = Some(format!("the node stopped at case {} ({}): {why}", i + 1, case.id));
            } else if silent >= options.give_up_after {
                stopped = Some(format!("the node stopped answering: {silent} cases in a row without a result"));
            }
        }
        let findings = judge::judge(chain, &case, &start, &outcome, &result_key, &options.tolerance);
        let g = Graded { passed: findings.is_empty(), findings, case, time: began.elapsed().as_secs_f64() };
        progress(&g);
        graded.push(g);
    }
    Ok(Report {
        kind: options.kind,
        robot: options.robot.clone(),
        namespace: ns.to_string(),
        seed: options.seed,
        passing: options.passing,
        cases: graded,
        time: run_started.elapsed().as_secs_f64(),
    })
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
