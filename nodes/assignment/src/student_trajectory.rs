//! What a student's Rust trajectory node runs on ([`serve_trajectory`]): the same contract as
//! the Python skeleton's `braco_node.py` (ARCHITECTURE.md, "The assignment"): the query
//! `P/trajectory/compute` (a `TrajectoryGoal`) answered by the student's function of the
//! profile asked, its samples as a `JointTrajectory`, or an error reply saying why not.
//!
//! ```no_run
//! use braco_assignment::{student::Assignment, student_trajectory::{serve_trajectory, Sample, TrajectoryFns}};
//!
//! fn cubic(via: &[Vec<f64>], times: &[f64], dt: f64) -> Result<Vec<Sample>, String> { Err("not implemented yet".into()) }
//! fn quintic(via: &[Vec<f64>], times: &[f64], dt: f64) -> Result<Vec<Sample>, String> { Err("not implemented yet".into()) }
//! fn trapezoidal(via: &[Vec<f64>], v: &[f64], a: &[f64], dt: f64) -> Result<Vec<Sample>, String> {
//!     Err("not implemented yet".into())
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     let a = Assignment { robot: "arm_model", namespace: "arm_model", controllers: &[] };
//!     serve_trajectory(&a, TrajectoryFns { cubic, quintic, trapezoidal })
//! }
//! ```

use std::process::ExitCode;

use braco_kinematics::Chain;
use braco_msgs::{services::TRAJECTORY_COMPUTE, JointTrajectory, JointTrajectoryPoint, TrajectoryGoal};

use crate::student::{guarded, Assignment};

/// One sample: `(t, q, qd, qdd)`, s from the start, rad, rad/s, rad/s², one value per joint.
pub type Sample = (f64, Vec<f64>, Vec<f64>, Vec<f64>);
/// A polynomial profile: via points, their times (s), the step (s).
pub type PolynomialFn = fn(&[Vec<f64>], &[f64], f64) -> Result<Vec<Sample>, String>;
/// The trapezoidal profile: via points, velocity and acceleration limits per joint, the step.
pub type TrapezoidalFn = fn(&[Vec<f64>], &[f64], &[f64], f64) -> Result<Vec<Sample>, String>;

/// The three functions of a trajectory node.
#[derive(Debug, Clone, Copy)]
pub struct TrajectoryFns {
    pub cubic: PolynomialFn,
    pub quintic: PolynomialFn,
    pub trapezoidal: TrapezoidalFn,
}

/// Why a request has no trajectory: the caller's error reply.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct NoTrajectory(String);

/// The answer to one request.
fn compute(fns: &TrajectoryFns, chain: &Chain, goal: TrajectoryGoal) -> Result<JointTrajectory, NoTrajectory> {
    let dof = chain.dof();
    if goal.via.len() < 2 || goal.via.iter().any(|q| q.len() != dof) {
        return Err(NoTrajectory(format!("via points of {dof} joints, at least two")));
    }
    let samples = match goal.profile.as_str() {
        "cubic" | "quintic" => {
            let f = if goal.profile == "cubic" { fns.cubic } else { fns.quintic };
            let (via, times, dt) = (goal.via.clone(), goal.times.clone(), goal.dt);
            guarded(&goal.profile, move || f(&via, &times, dt))
        }
        "trapezoidal" => {
            let f = fns.trapezoidal;
            let (via, v, a, dt) = (goal.via.clone(), goal.max_velocity.clone(), goal.max_acceleration.clone(), goal.dt);
            guarded("trapezoidal", move || f(&via, &v, &a, dt))
        }
        other => return Err(NoTrajectory(format!("no profile `{other}`: cubic, quintic or trapezoidal"))),
    }
    .map_err(NoTrajectory)?;
    let points = samples
        .into_iter()
        .map(|(t, q, qd, qdd)| JointTrajectoryPoint {
            positions: q,
            velocities: qd,
            accelerations: qdd,
            effort: vec![],
            time_from_start: t,
        })
        .collect();
    Ok(JointTrajectory { stamp: 0.0, joint_names: chain.joint_names(), points })
}

/// Runs a trajectory node until Ctrl-C; the exit code says whether it could start.
pub fn serve_trajectory(a: &Assignment, fns: TrajectoryFns) -> ExitCode {
    crate::student::block_on("trajectory_node", run(a, fns))
}

async fn run(a: &Assignment, fns: TrajectoryFns) -> Result<(), String> {
    let shutdown = braco_runtime::shutdown_signal();
    let (chain, ns, session, node) = crate::student::open(a, "trajectory_node").await?;

    let _service = node
        .serve(&TRAJECTORY_COMPUTE, move |goal: TrajectoryGoal| {
            let chain = chain.clone();
            async move { compute(&fns, &chain, goal) }
        })
        .await
        .map_err(|e| e.to_string())?;
    println!("trajectory node ready: {}", TRAJECTORY_COMPUTE.key(&ns));
    shutdown.await;
    braco_runtime::close(&session).await;
    Ok(())
}
