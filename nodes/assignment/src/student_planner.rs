//! What a student's Rust planner runs on ([`serve_planner`]): the same contract as the Python
//! skeleton's `braco_node.py` (ARCHITECTURE.md, "The assignment"): the query `P/planner/plan`
//! (a `PlanGoal`) answered with the student's path as a `PlanResult`; the student's checks
//! ([`Checks`]) asked of braco's kinematics node, `P/collision/check`.
//!
//! ```no_run
//! use braco_assignment::{student::Assignment, student_planner::{serve_planner, Checks, StdRng}};
//!
//! fn plan(start: &[f64], goal: &[f64], checks: &Checks, rng: &mut StdRng) -> Result<Vec<Vec<f64>>, String> {
//!     Err("not implemented yet".into())
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     let a = Assignment { robot: "arm_model", namespace: "arm_model", controllers: &[] };
//!     serve_planner(&a, plan)
//! }
//! ```

use std::{process::ExitCode, time::Duration};

use braco_kinematics::Chain;
use braco_msgs::{
    services::{COLLISION_CHECK, PLANNER_PLAN},
    CollisionCheck, CollisionReport, Format, MotionStatus, PlanGoal, PlanResult,
};
use braco_runtime::Client;
pub use rand::{rngs::StdRng, Rng, SeedableRng};

use crate::student::{guarded, Assignment};

/// A student's planner: a path from `start` to `goal` (joint values, rad), start first and
/// goal last, the arm moving straight in joint space between two waypoints; `Err("why")`
/// when there is none. `rng` is seeded by the request.
pub type PlanFn = fn(&[f64], &[f64], &Checks, &mut StdRng) -> Result<Vec<Vec<f64>>, String>;

/// s to wait for braco's kinematics node to answer a check.
const CHECK_TIMEOUT: Duration = Duration::from_secs(10);

/// braco's collision checks, as its own planner makes them: asked of the kinematics node.
pub struct Checks {
    client: Client<CollisionCheck, CollisionReport>,
    runtime: tokio::runtime::Handle,
    asked: std::sync::atomic::AtomicU64,
}

impl std::fmt::Debug for Checks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Checks").field("key", &self.client.key()).field("asked", &self.asked).finish_non_exhaustive()
    }
}

impl Checks {
    fn ask(&self, configurations: Vec<Vec<f64>>, motion: bool) -> Result<bool, String> {
        self.asked.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let request = CollisionCheck { configurations, motion };
        let report = self
            .runtime
            .block_on(self.client.call(&request, CHECK_TIMEOUT))
            .map_err(|e| format!("{}: {e} (is braco's kinematics node running beside yours, `braco launch`?)", self.client.key()))?;
        report.free.first().copied().ok_or_else(|| format!("{} answered no check", self.client.key()))
    }

    /// Whether the arm at `q` touches nothing (the scene's obstacles, the floor, itself).
    pub fn is_free(&self, q: &[f64]) -> Result<bool, String> {
        self.ask(vec![q.to_vec()], false)
    }

    /// Whether the whole straight motion from `a` to `b` is free.
    pub fn motion_is_free(&self, a: &[f64], b: &[f64]) -> Result<bool, String> {
        self.ask(vec![a.to_vec(), b.to_vec()], true)
    }
}

/// Runs a planner until Ctrl-C; the exit code says whether it could start.
pub fn serve_planner(a: &Assignment, plan: PlanFn) -> ExitCode {
    crate::student::block_on("planner_node", run(a, plan))
}

/// Why a request gets no path: the caller's error reply (a bad request; "no path" is a result).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct BadRequest(String);

/// One request, planned (on a thread of its own: the checks wait on the network).
fn answer(plan: PlanFn, chain: &Chain, checks: &Checks, goal: &PlanGoal) -> PlanResult {
    let names = chain.joint_names();
    let refused = |message: String| PlanResult {
        id: goal.id.clone(),
        status: MotionStatus::Rejected,
        message,
        name: names.clone(),
        ..Default::default()
    };
    let ok = |q: &[f64]| q.len() == chain.dof() && q.iter().all(|v| v.is_finite());
    if !ok(&goal.start) || !ok(&goal.position) {
        return refused(format!(
            "the start {:?} and the goal {:?} must be {} finite joint values each",
            goal.start,
            goal.position,
            chain.dof()
        ));
    }
    let mut rng = StdRng::seed_from_u64(goal.seed);
    let began = std::time::Instant::now();
    let (start, target) = (goal.start.clone(), goal.position.clone());
    // The student's function, a panic turned into an answer.
    let path = guarded("plan", std::panic::AssertUnwindSafe(|| plan(&start, &target, checks, &mut rng)));
    match path {
        Ok(path) if !path.is_empty() => PlanResult {
            id: goal.id.clone(),
            status: MotionStatus::Succeeded,
            message: format!("{} waypoints", path.len()),
            name: names.clone(),
            path,
            iterations: checks.asked.load(std::sync::atomic::Ordering::Relaxed),
            planning_time: began.elapsed().as_secs_f64(),
            ..Default::default()
        },
        Ok(_) => refused("no path".into()),
        Err(why) => refused(why),
    }
}

async fn run(a: &Assignment, plan: PlanFn) -> Result<(), String> {
    let shutdown = braco_runtime::shutdown_signal();
    let (chain, ns, session, node) = crate::student::open(a, "planner_node").await?;

    let runtime = tokio::runtime::Handle::current();
    let (checks_session, checks_ns) = (session.clone(), ns.clone());
    let _service = node
        .serve(&PLANNER_PLAN, move |goal: PlanGoal| {
            let (chain, runtime) = (chain.clone(), runtime.clone());
            let client = Client::on(&checks_session, &COLLISION_CHECK, &checks_ns, Format::Postcard);
            async move {
                let checks = Checks { client, runtime, asked: Default::default() };
                tokio::task::spawn_blocking(move || answer(plan, &chain, &checks, &goal)).await.map_err(|e| BadRequest(e.to_string()))
            }
        })
        .await
        .map_err(|e| e.to_string())?;
    println!("planning node ready: {} (checks on {})", PLANNER_PLAN.key(&ns), COLLISION_CHECK.key(&ns));
    shutdown.await;
    braco_runtime::close(&session).await;
    Ok(())
}
