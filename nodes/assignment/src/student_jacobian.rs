//! What a student's Rust Jacobian node runs on ([`serve_jacobian`]): the same contract as
//! the Python skeleton's `braco_node.py` (ARCHITECTURE.md, "The assignment"), around the
//! student's three functions.
//!
//! ```no_run
//! use braco_assignment::{student::Assignment, student_jacobian::{serve_jacobian, DMatrix, JacobianFns, Vector3}};
//!
//! fn jacobian(q: &[f64]) -> Result<DMatrix<f64>, String> { Err("not implemented yet".into()) }
//! fn manipulability(j: &DMatrix<f64>) -> Result<f64, String> { Err("not implemented yet".into()) }
//! fn joint_velocities(j: &DMatrix<f64>, v: &Vector3<f64>, floor: f64) -> Result<Vec<f64>, String> {
//!     Err("not implemented yet".into())
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     let a = Assignment { robot: "arm_model", namespace: "arm_model", controllers: &["j1", "j2", "j3"] };
//!     serve_jacobian(&a, JacobianFns { jacobian, manipulability, joint_velocities })
//! }
//! ```
//!
//! - `P/jacobian/compute` (`JointGoal` → `Jacobian`): the student's Jacobian and
//!   manipulability at the joints asked for, or a message saying why not;
//! - `P/velocity/goal` (`VelocityGoal`): at every joint state, the student's joint velocities
//!   at the commanded joints, integrated by the states' time step (in steps of at most
//!   1/50 s, each with its own Jacobian) into the position controllers' commands, until the
//!   duration has passed (`succeeded`), the student's function stops the arm (`aborted` with
//!   its reason; `rejected` before the first step), a joint would pass its limit, or a newer
//!   goal comes (`preempted`).

use std::{convert::Infallible, process::ExitCode, time::Duration};

use braco_kinematics::Chain;
use braco_msgs::{services::JACOBIAN_COMPUTE, topics, Float64, Jacobian, JointGoal, JointState, MotionResult, MotionStatus, VelocityGoal};
use braco_runtime::{Publisher, Queue};

pub use nalgebra::{DMatrix, Vector3};

use crate::student::{guarded, Assignment};

/// A student's Jacobian at joint angles q (rad, root to tip): 6 × n, rows vx, vy, vz (m/s)
/// then ωx, ωy, ωz (rad/s) of the tip in the base frame, a column per joint.
pub type JacobianFn = fn(&[f64]) -> Result<DMatrix<f64>, String>;
/// A student's manipulability of a Jacobian: `sqrt(det(Jv Jvᵀ))` of its linear rows.
pub type ManipulabilityFn = fn(&DMatrix<f64>) -> Result<f64, String>;
/// A student's resolved rate: the joint velocities (rad/s) that move the tip at `v` (m/s, base
/// frame), or `Err("why")` to stop the arm (near a singularity: the manipulability below
/// `min_manipulability`).
pub type JointVelocitiesFn = fn(&DMatrix<f64>, &Vector3<f64>, f64) -> Result<Vec<f64>, String>;

/// The three functions of a Jacobian node.
#[derive(Debug, Clone, Copy)]
pub struct JacobianFns {
    pub jacobian: JacobianFn,
    pub manipulability: ManipulabilityFn,
    pub joint_velocities: JointVelocitiesFn,
}

/// Runs a Jacobian node until Ctrl-C: `P/jacobian/compute` answered by `jacobian` and
/// `manipulability`, `P/velocity/goal` carried out by `joint_velocities` at every joint state
/// (as the Python skeleton's `braco_node.py` does); the exit code says whether it could start.
pub fn serve_jacobian(a: &Assignment, fns: JacobianFns) -> ExitCode {
    crate::student::block_on("jacobian_node", run(a, fns))
}

/// s of wall-clock time without joint_states before a goal gives up (no simulator?).
const SILENCE: Duration = Duration::from_secs(10);

/// s: the longest step of a velocity goal integrated with one Jacobian, the period of
/// joint_state_controller's publish_rate (50 Hz); a longer gap between states is cut into these.
const STEP: f64 = 1.0 / 50.0;

/// The joints `dt` s on from `q` at the student's joint velocities for `v` (m/s), or why not
/// (the student's function stopped the arm, or a joint would pass its limit).
fn step(fns: &JacobianFns, chain: &Chain, floor: f64, v: &Vector3<f64>, q: &[f64], dt: f64) -> Result<Vec<f64>, String> {
    let j = jacobian_at(fns, chain.dof(), q)?;
    let (f, v) = (fns.joint_velocities, *v);
    let qdot = guarded("joint_velocities", move || f(&j, &v, floor))?;
    if qdot.len() != chain.dof() || !qdot.iter().all(|w| w.is_finite()) {
        return Err(format!("joint_velocities returned {qdot:?}, not {} finite joint velocities", chain.dof()));
    }
    let next: Vec<f64> = q.iter().zip(&qdot).map(|(a, w)| a + w * dt).collect();
    match chain.joints().iter().zip(&next).find(|(j, x)| **x < j.lower || **x > j.upper) {
        Some((j, x)) => Err(format!("stopped at the joint limits: `{}` = {x:.4} is outside [{}, {}]", j.name, j.lower, j.upper)),
        None => Ok(next),
    }
}

/// The joints `span` s on from `q`, in steps of at most [`STEP`] each with its own Jacobian:
/// (the joints reached, the steps taken, why they stopped short if they did).
fn advance(fns: &JacobianFns, chain: &Chain, floor: f64, v: &Vector3<f64>, q: &[f64], span: f64) -> (Vec<f64>, usize, Option<String>) {
    let steps = (span / STEP - 1e-9).ceil().max(1.0) as usize;
    let dt = span / steps as f64;
    let mut q = q.to_vec();
    for taken in 0..steps {
        match step(fns, chain, floor, v, &q, dt) {
            Ok(next) => q = next,
            Err(why) => return (q, taken, Some(why)),
        }
    }
    (q, steps, None)
}

/// The student's Jacobian at `q`, checked: 6 × n and finite.
fn jacobian_at(fns: &JacobianFns, dof: usize, q: &[f64]) -> Result<DMatrix<f64>, String> {
    let f = fns.jacobian;
    let q = q.to_vec();
    let j = guarded("jacobian", move || f(&q))?;
    if j.shape() != (6, dof) {
        return Err(format!("jacobian returned a {} × {} matrix, not 6 × {dof}", j.nrows(), j.ncols()));
    }
    if !j.iter().all(|v| v.is_finite()) {
        return Err("jacobian returned a matrix with NaN or infinity".into());
    }
    Ok(j)
}

/// The `P/jacobian/compute` answer for a request.
fn compute(fns: &JacobianFns, chain: &Chain, goal: &JointGoal) -> Jacobian {
    let name = chain.joint_names();
    let q = match chain.order(&goal.name, &goal.position) {
        Ok(q) => q,
        Err(e) => return Jacobian { name, position: goal.position.clone(), message: e.to_string(), ..Default::default() },
    };
    let answer = jacobian_at(fns, chain.dof(), &q).and_then(|j| {
        let m = fns.manipulability;
        let jj = j.clone();
        let manipulability = guarded("manipulability", move || m(&jj))?;
        Ok((j, manipulability))
    });
    match answer {
        Ok((j, manipulability)) => {
            let matrix = (0..6).flat_map(|r| (0..chain.dof()).map(move |c| (r, c))).map(|(r, c)| j[(r, c)]).collect();
            Jacobian { name, position: q, matrix, manipulability, message: String::new() }
        }
        Err(message) => Jacobian { name, position: q, message, ..Default::default() },
    }
}

pub(crate) async fn run(a: &Assignment, fns: JacobianFns) -> Result<(), String> {
    let shutdown = braco_runtime::shutdown_signal();
    let (chain, ns, session, node) = crate::student::open(a, "jacobian_node").await?;
    let floor = crate::jacobian::floor(&chain);
    let c = chain.clone();
    let _service = node
        .serve(&JACOBIAN_COMPUTE, move |g: JointGoal| {
            let c = c.clone();
            async move { Ok::<_, Infallible>(compute(&fns, &c, &g)) }
        })
        .await
        .map_err(|e| e.to_string())?;
    let mut goals = node.subscriber(&topics::VELOCITY_GOAL, Queue::Fifo(16)).await.map_err(|e| e.to_string())?;
    let mut states = node.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await.map_err(|e| e.to_string())?;
    let results = node.publisher(&topics::VELOCITY_RESULT).await.map_err(|e| e.to_string())?;
    let mut commands = Vec::new();
    for controller in a.controllers {
        let topic = topics::controller_command(controller).map_err(|e| e.to_string())?;
        commands.push(node.publisher(&topic).await.map_err(|e| e.to_string())?);
    }
    println!(
        "jacobian node ready: {}, goals on {}, results on {}",
        JACOBIAN_COMPUTE.key(&ns),
        topics::VELOCITY_GOAL.key(&ns),
        topics::VELOCITY_RESULT.key(&ns)
    );
    let serve = async {
        while let Ok(goal) = goals.recv().await {
            let result = follow(&fns, &chain, floor, &goal, &mut states, &commands, &mut goals).await;
            println!("velocity goal {:?}: {:?} {}", result.id, result.status, result.message);
            results.publish(&result).await;
        }
    };
    tokio::select! {
        _ = serve => {}
        _ = shutdown => {}
    }
    braco_runtime::close(&session).await;
    Ok(())
}

/// The next joint state, or none within [`SILENCE`].
async fn next_state(states: &mut braco_runtime::Subscriber<JointState>) -> Option<JointState> {
    tokio::time::timeout(SILENCE, states.recv()).await.ok().and_then(Result::ok)
}

/// One velocity goal, carried out; its result.
async fn follow(
    fns: &JacobianFns,
    chain: &Chain,
    floor: f64,
    goal: &VelocityGoal,
    states: &mut braco_runtime::Subscriber<JointState>,
    commands: &[Publisher<Float64>],
    goals: &mut braco_runtime::Subscriber<VelocityGoal>,
) -> MotionResult {
    let names = chain.joint_names();
    let result = |status, message: String, commanded: &[f64], measured: &[f64], stamp| MotionResult {
        stamp,
        id: goal.id.clone(),
        status,
        message,
        name: names.clone(),
        commanded: commanded.to_vec(),
        measured: measured.to_vec(),
        ..Default::default()
    };
    let v = Vector3::from(goal.linear);
    if !v.iter().all(|x| x.is_finite()) || !goal.duration.is_finite() || goal.duration < 0.0 {
        return result(
            MotionStatus::Rejected,
            format!("linear {:?} m/s for {} s is not a finite velocity and time", goal.linear, goal.duration),
            &[],
            &[],
            0.0,
        );
    }
    let Some(first) = next_state(states).await else {
        return result(MotionStatus::TimedOut, "no joint_states: is the simulator running?".into(), &[], &[], 0.0);
    };
    let Ok(mut commanded) = chain.state_of(&first.name, &first.position) else {
        return result(MotionStatus::Rejected, "the joint_states do not name this chain's joints".into(), &[], &[], first.stamp);
    };
    let (started, mut last, mut moved) = (first.stamp, first.stamp, false);
    loop {
        let Some(s) = next_state(states).await else {
            return result(
                MotionStatus::TimedOut,
                format!("no joint_states for {} s: is the simulator running?", SILENCE.as_secs()),
                &commanded,
                &[],
                last,
            );
        };
        let q = chain.state_of(&s.name, &s.position).unwrap_or_default();
        // A newer goal preempts this one, and is dropped with it: its sender sends it again.
        if let Ok(Some(_newer)) = goals.try_recv().await {
            return result(MotionStatus::Preempted, "replaced by a newer goal (send it again)".into(), &commanded, &q, s.stamp);
        }
        // The time up to this state, or to the end of the duration if it came later, in steps
        // of at most STEP, each with its own Jacobian: a node that was too slow to see some
        // states (a busy machine) commands the path a quick one does.
        let end = s.stamp.min(started + goal.duration);
        let (next, taken, stopped) = advance(fns, chain, floor, &v, &commanded, end - last);
        last = end;
        if taken > 0 {
            (commanded, moved) = (next, true);
            for (p, c) in commands.iter().zip(&commanded) {
                p.publish(&Float64 { data: *c }).await;
            }
        }
        if let Some(why) = stopped {
            let status = if moved { MotionStatus::Aborted } else { MotionStatus::Rejected };
            return result(status, why, &commanded, &q, s.stamp);
        }
        if s.stamp - started >= goal.duration - 1e-9 {
            return result(MotionStatus::Succeeded, String::new(), &commanded, &q, s.stamp);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::OnceLock;

    use super::*;

    fn arm() -> &'static Chain {
        static ARM: OnceLock<Chain> = OnceLock::new();
        ARM.get_or_init(|| Chain::new(&braco_robot::Robot::load("arm_model").unwrap(), None).unwrap())
    }

    fn jacobian(q: &[f64]) -> Result<DMatrix<f64>, String> {
        let j = arm().jacobian(q).map_err(|e| e.to_string())?;
        Ok(DMatrix::from_fn(6, j.ncols(), |r, c| j[(r, c)]))
    }

    fn manipulability(j: &DMatrix<f64>) -> Result<f64, String> {
        let jv = j.rows(0, 3).into_owned();
        Ok((&jv * jv.transpose()).determinant().max(0.0).sqrt())
    }

    fn joint_velocities(j: &DMatrix<f64>, v: &Vector3<f64>, floor: f64) -> Result<Vec<f64>, String> {
        let m = manipulability(j)?;
        if m < floor {
            return Err(format!("near a singularity: {m:.2e}"));
        }
        let jv = j.rows(0, 3).into_owned();
        let inverse = (&jv * jv.transpose()).try_inverse().ok_or("no inverse")?;
        Ok((jv.transpose() * (inverse * DMatrix::from_column_slice(3, 1, v.as_slice()))).iter().copied().collect())
    }

    const FNS: JacobianFns = JacobianFns { jacobian, manipulability, joint_velocities };

    /// A node too slow to see fifteen joint states integrates the gap as fifteen steps, and so
    /// commands what a quick node does; into a singularity it stops where a quick one stops.
    #[test]
    fn a_gap_between_joint_states_is_integrated_as_the_states_a_quick_node_would_have_seen() {
        let (chain, floor) = (arm(), crate::jacobian::floor(arm()));
        let v = Vector3::new(0.05, 0.0, 0.0);
        let start = [0.3, 0.6, -0.9];
        let (slow, taken, stopped) = advance(&FNS, chain, floor, &v, &start, 15.0 * STEP);
        assert_eq!((taken, stopped), (15, None));
        let mut quick = start.to_vec();
        for _ in 0..15 {
            quick = advance(&FNS, chain, floor, &v, &quick, STEP).0;
        }
        assert!(slow.iter().zip(&quick).all(|(a, b)| (a - b).abs() < 1e-12), "{slow:?} against {quick:?}");
        // Outward until the arm is stretched: one long gap stops at the floor, at the step a
        // quick node stops at (one Euler step of 20 ms past it would go much farther).
        let out = Vector3::new(0.5, 0.0, 0.0);
        let (at, _, why) = advance(&FNS, chain, floor, &out, &start, 10.0);
        assert!(why.is_some_and(|w| w.contains("near a singularity")));
        let m = manipulability(&jacobian(&at).unwrap()).unwrap();
        assert!(m >= floor * 0.5, "stopped at a manipulability of {m:.3e}, the floor {floor:.3e}");
    }
}
