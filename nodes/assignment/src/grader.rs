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
use braco_msgs::{Format, JointGoal, JointState, Message, MotionResult, PoseGoal};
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
    pub namespace: String,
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
    /// Where results are listened for besides `P/<kind>/result` (`**/fk/result`; a
    /// classroom's `lab/**/fk/result`): one there is a node that ignores its namespace.
    pub results_anywhere: String,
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
    #[error("zenoh: {0}")]
    Zenoh(String),
}

fn zerr(e: impl std::fmt::Display) -> GradeError {
    GradeError::Zenoh(e.to_string())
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
    let ns = options.namespace.trim_matches('/');
    let kind = options.kind.as_str();
    let (goal_key, result_key, states_key) = (format!("{ns}/{kind}/goal"), format!("{ns}/{kind}/result"), format!("{ns}/joint_states"));
    let run_started = Instant::now();

    let joints: Arc<Mutex<Option<JointState>>> = Arc::default();
    let j = joints.clone();
    let _states = session
        .declare_subscriber(&states_key)
        .callback(move |s| {
            if let Ok(m) = JointState::decode(&s.payload().to_bytes(), Some(&s.encoding().to_string())) {
                if let Ok(mut j) = j.lock() {
                    *j = Some(m);
                }
            }
        })
        .await
        .map_err(zerr)?;
    let everywhere = options.results_anywhere.clone();
    let (tx, mut heard) = mpsc::channel::<Heard>(256);
    let expected = result_key.clone();
    let _results = session
        .declare_subscriber(&everywhere)
        .callback(move |s| {
            let key = s.key_expr().to_string();
            let h = match MotionResult::decode(&s.payload().to_bytes(), Some(&s.encoding().to_string())) {
                Ok(r) => Heard::Result(Box::new(r), key),
                Err(e) if key == expected => Heard::Garbage(e.to_string()),
                Err(_) => return,
            };
            let _ = tx.try_send(h);
        })
        .await
        .map_err(zerr)?;
    let publisher = session.declare_publisher(goal_key.clone()).encoding(braco_msgs::JSON_ENCODING).await.map_err(zerr)?;

    // The node and the arm, before the first case.
    let deadline = Instant::now() + Duration::from_secs_f64(options.startup);
    loop {
        if let Some(why) = exited() {
            return Err(GradeError::NodeExited(why));
        }
        let matching = publisher.matching_status().await.map(|m| m.matching()).unwrap_or(false);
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
            .and_then(|s| braco_kinematics_nodes::chain_state(chain, &s.name, &s.position).ok())
            .unwrap_or_else(|| chain.mid_limits());
        let began = Instant::now();
        let outcome = if let Some(why) = &stopped {
            Outcome::NotRun { reason: why.clone() }
        } else {
            let payload = match &case.goal {
                Goal::Joints(q) => {
                    JointGoal { id: id.clone(), name: chain.joint_names(), position: q.clone(), duration: None }.encode(Format::Json)
                }
                Goal::Position(p) => PoseGoal { id: id.clone(), position: *p, ..Default::default() }.encode(Format::Json),
            };
            while heard.try_recv().is_ok() {}
            publisher.put(payload).await.map_err(zerr)?;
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
