//! Motion goals (crate `braco-motion`): `P/fk/goal` (joint positions) and `P/ik/goal` (a tip
//! position) move the arm
//! through its position controllers, watch `P/joint_states` until it settles, and publish a
//! [`MotionResult`] on `P/fk/result` or `P/ik/result`.
//!
//! A `duration` makes the setpoint follow a cubic (zero velocity at both ends) from the current
//! joints to the goal over that many seconds, instead of a step.
//!
//! The set-point is sent again with each `P/joint_states` until the goal ends, so a command
//! lost on the way (a controller manager restarted mid-goal, a subscription not yet known
//! through a router) does not leave the goal waiting for its timeout.
//!
//! One goal at a time: a new goal preempts the one moving. A goal that cannot be met
//! (wrong joints, NaN, outside the limits, unreachable) gets a `rejected` result with the
//! reason, and nothing moves.
//!
//! What the goals compute is a [`Kinematics`]: braco's own ([`BuiltIn`]), or a student's
//! functions (the course's assignment, `braco-assignment`), carried out the same way.

use std::sync::Arc;

use braco_kinematics::{ik, Chain};
use braco_msgs::{topics, Float64, JointGoal, JointState, MotionResult, MotionStatus, PoseGoal};
use braco_runtime::{Error, Node, Publisher, Queue, Received};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

/// The kinematics behind motion goals.
pub trait Kinematics: Send + Sync + 'static {
    /// The tip pose (in the chain's root frame) for chain-order joint values, or why there is
    /// none. An IK-only node says it has no FK: its results carry no predicted pose.
    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, String>;
    /// Every solution for the goal, chain order, the one to carry out first; or why there is
    /// none (the goal is refused with that reason). `current`: the joints now.
    fn inverse(&self, goal: &PoseGoal, current: &[f64]) -> Result<Vec<Vec<f64>>, String>;
}

/// braco's kinematics: FK of the chain, and IK by [`solve`] (geometric for yaw–pitch–pitch
/// arms, numerical otherwise), nearest to the current joints first.
#[derive(Debug, Clone)]
pub struct BuiltIn(pub Arc<Chain>);

impl Kinematics for BuiltIn {
    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, String> {
        self.0.fk(q).map_err(|e| e.to_string())
    }
    fn inverse(&self, goal: &PoseGoal, current: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        let r = solve(&self.0, goal, current);
        if r.status == MotionStatus::Rejected {
            return Err(r.message);
        }
        Ok(r.solutions)
    }
}

/// The IK answer to a goal as a result (not yet carried out): every solution, the first within
/// the joint limits commanded, its FK predicted; `rejected` with the reason when there is none.
pub fn plan(chain: &Chain, kinematics: &dyn Kinematics, goal: &PoseGoal, current: &[f64]) -> MotionResult {
    let mut r = MotionResult { id: goal.id.clone(), name: chain.joint_names(), ..Default::default() };
    if !goal.position.iter().all(|v| v.is_finite()) {
        return rejected(r, format!("the target position {:?} is not finite", goal.position));
    }
    let solutions = match kinematics.inverse(goal, current) {
        Ok(s) if s.is_empty() => return rejected(r, "no solution: the target is out of reach".into()),
        Ok(s) => s,
        Err(e) => return rejected(r, e),
    };
    r.solutions = solutions;
    let Some(best) = r.solutions.iter().find(|q| q.len() == chain.dof() && chain.within_limits(q, LIMIT_SLACK)) else {
        let m = format!("none of the {} solution(s) is within the joint limits of {}", r.solutions.len(), chain.joint_names().join(", "));
        return rejected(r, m);
    };
    r.commanded = best.clone();
    let target = Vector3::from(goal.position);
    if let Ok(tip) = kinematics.forward(best) {
        r.predicted = pose_msg(&tip);
        r.position_error = (tip.translation.vector - target).norm();
    }
    r
}

/// How goals are carried out.
#[derive(Debug, Clone)]
pub struct MotionConfig {
    /// The position controller of each chain joint, chain order.
    pub controllers: Vec<String>,
    /// rad or m: every joint within this of its command counts as there.
    pub tolerance: f64,
    /// rad/s or m/s: and slower than this.
    pub settle_velocity: f64,
    /// s of simulated time a goal may take to settle once the move itself is done (a timed
    /// move's duration, or a step's travel at the joints' velocity limits).
    pub timeout: f64,
    /// Take `P/fk/goal` (a node with FK).
    pub fk_goals: bool,
    /// Take `P/ik/goal` (a node with IK).
    pub ik_goals: bool,
}

impl Default for MotionConfig {
    /// What `braco launch` and a student's Rust node both use: settled when every joint is
    /// within 2e-4 rad of its command and slower than 5e-3 rad/s, timed out 10 s of simulated
    /// time after the move itself; both kinds of goal taken; no controllers (give them).
    fn default() -> Self {
        MotionConfig { controllers: Vec::new(), tolerance: 2e-4, settle_velocity: 5e-3, timeout: 10.0, fk_goals: true, ik_goals: true }
    }
}

struct Active {
    id: String,
    ik: bool,
    /// Cartesian moves: the joint waypoints still to command, in order.
    waypoints: std::collections::VecDeque<Vec<f64>>,
    commanded: Vec<f64>,
    target: Option<Vector3<f64>>,
    started: f64,
    /// A timed move: from these joints to `commanded` over `duration` s (a cubic in time).
    timed: Option<(Vec<f64>, f64)>,
    /// s the move itself takes: a timed move's duration, or for a step the slowest joint's
    /// travel at its velocity limit. The timeout counts after it.
    duration: f64,
    solutions: Vec<Vec<f64>>,
}

/// Starts the goal handling; it runs until the task is aborted.
pub async fn spawn(
    node: Node,
    chain: Arc<Chain>,
    kinematics: Arc<dyn Kinematics>,
    config: MotionConfig,
) -> Result<tokio::task::JoinHandle<()>, Error> {
    if config.controllers.len() != chain.dof() {
        return Err(Error::Setup {
            node: node.name().into(),
            reason: format!(
                "motion goals need a position controller for each of {} joints ({}); found {}",
                chain.dof(),
                chain.joint_names().join(", "),
                config.controllers.len()
            ),
        });
    }
    let mut commands = Vec::new();
    for c in &config.controllers {
        commands.push(node.publisher(&topics::controller_command(c)?).await?);
    }
    let mut fk_goals = if config.fk_goals { Some(node.subscriber(&topics::FK_GOAL, Queue::Fifo(16)).await?) } else { None };
    let mut ik_goals = if config.ik_goals { Some(node.subscriber(&topics::IK_GOAL, Queue::Fifo(16)).await?) } else { None };
    let mut states = node.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await?;
    let fk_result = node.publisher(&topics::FK_RESULT).await?;
    let ik_result = node.publisher(&topics::IK_RESULT).await?;
    Ok(tokio::spawn(async move {
        let mut active: Option<Active> = None;
        let mut last: Option<JointState> = None;
        loop {
            tokio::select! {
                g = next_goal(&mut fk_goals) => {
                    let g = match accept(g, &chain, &*kinematics, &last, &fk_result).await {
                        Some(Some(g)) => g,
                        Some(None) => continue,
                        None => return,
                    };
                    preempt(&mut active, &chain, &*kinematics, &last, &fk_result, &ik_result).await;
                    match check_fk(&chain, &g).and_then(|q| kinematics.forward(&q).map(|_| q)) {
                        Ok(q) => {
                            let timed = timed_move(&g.duration, &last, &chain);
                            if timed.is_none() {
                                command(&commands, &q).await;
                            }
                            let duration = timed.as_ref().map_or_else(|| travel_time(&chain, &last, &q), |t| t.1);
                            active = Some(Active { id: g.id, ik: false, waypoints: Default::default(), commanded: q, target: None, duration, timed, started: last.as_ref().map_or(0.0, |s| s.stamp), solutions: vec![] });
                        }
                        Err(message) => {
                            let r = result(&chain, &*kinematics, &g.id, MotionStatus::Rejected, message, &[], last.as_ref());
                            fk_result.publish(&r).await;
                        }
                    }
                }
                g = next_goal(&mut ik_goals) => {
                    let g = match accept(g, &chain, &*kinematics, &last, &ik_result).await {
                        Some(Some(g)) => g,
                        Some(None) => continue,
                        None => return,
                    };
                    preempt(&mut active, &chain, &*kinematics, &last, &fk_result, &ik_result).await;
                    let current = last.as_ref().and_then(|s| chain.state_of(&s.name, &s.position).ok()).unwrap_or_else(|| chain.mid_limits());
                    let mut r = plan(&chain, &*kinematics, &g, &current);
                    let mut waypoints = std::collections::VecDeque::new();
                    if g.cartesian && r.status != MotionStatus::Rejected {
                        match straight_line(&chain, &*kinematics, &g, &current) {
                            Ok(w) => waypoints = w,
                            Err(reason) => { r.status = MotionStatus::Rejected; r.message = reason; }
                        }
                    }
                    if r.status == MotionStatus::Rejected {
                        let mut r = r;
                        r.stamp = last.as_ref().map_or(0.0, |s| s.stamp);
                        if let Some(s) = &last { r.measured = chain.state_of(&s.name, &s.position).unwrap_or_default(); }
                        ik_result.publish(&r).await;
                    } else {
                        let first = waypoints.pop_front().unwrap_or_else(|| r.commanded.clone());
                        let timed = if g.cartesian { None } else { timed_move(&g.duration, &last, &chain) };
                        if timed.is_none() {
                            command(&commands, &first).await;
                        }
                        let duration = timed.as_ref().map_or_else(|| travel_time(&chain, &last, &r.commanded), |t| t.1);
                        active = Some(Active { id: g.id, ik: true, waypoints, duration, timed, commanded: if g.cartesian { first } else { r.commanded.clone() }, target: Some(Vector3::from(g.position)), started: last.as_ref().map_or(0.0, |s| s.stamp), solutions: r.solutions });
                    }
                }
                s = states.recv() => {
                    let Ok(s) = s else { return };
                    if let Some(a) = &mut active {
                        if let Ok(q) = chain.state_of(&s.name, &s.position) {
                            // A timed move: the setpoint follows a cubic from start to goal.
                            if let Some((from, duration)) = &a.timed {
                                let tau = ((s.stamp - a.started) / duration).clamp(0.0, 1.0);
                                let blend = tau * tau * (3.0 - 2.0 * tau);
                                let set: Vec<f64> = from.iter().zip(&a.commanded).map(|(f, c)| f + (c - f) * blend).collect();
                                command(&commands, &set).await;
                                if tau < 1.0 {
                                    last = Some(s);
                                    continue;
                                }
                                a.timed = None;
                            }
                            // A Cartesian move: on to the next waypoint once near this one.
                            if !a.waypoints.is_empty() && q.iter().zip(&a.commanded).all(|(x, c)| (x - c).abs() <= WAYPOINT_TOLERANCE) {
                                if let Some(next) = a.waypoints.pop_front() {
                                    command(&commands, &next).await;
                                    a.commanded = next;
                                }
                                last = Some(s);
                                continue;
                            }
                            // The set-point again, with every state: a command lost on the way
                            // (sent before the controller's subscription was known, or to a
                            // controller manager that was restarted since) is made good.
                            command(&commands, &a.commanded).await;
                            let v = chain.state_of(&s.name, &s.velocity).unwrap_or_else(|_| vec![0.0; q.len()]);
                            let there = q.iter().zip(&a.commanded).all(|(x, c)| (x - c).abs() <= config.tolerance)
                                && v.iter().all(|w| w.abs() <= config.settle_velocity);
                            let late = s.stamp - a.started > config.timeout + a.duration;
                            if there || late {
                                let (status, message) = if there { (MotionStatus::Succeeded, String::new()) } else {
                                    (MotionStatus::TimedOut, format!("not within {} of the goal after {:.1} s", config.tolerance, config.timeout + a.duration))
                                };
                                let mut r = result(&chain, &*kinematics, &a.id, status, message, &a.commanded, Some(&s));
                                r.time_to_settle = s.stamp - a.started;
                                r.solutions = a.solutions.clone();
                                if let Some(t) = a.target {
                                    let p = r.reached.position;
                                    r.position_error = (Vector3::new(p.x, p.y, p.z) - t).norm();
                                }
                                if a.ik { ik_result.publish(&r).await } else { fk_result.publish(&r).await };
                                active = None;
                            }
                        }
                    }
                    last = Some(s);
                }
            }
        }
    }))
}

/// The next goal, or never when the node does not take goals of this kind.
async fn next_goal<T: braco_msgs::Message>(goals: &mut Option<braco_runtime::Subscriber<T>>) -> Result<Received<T>, Error> {
    match goals {
        Some(g) => g.recv_checked().await,
        None => std::future::pending().await,
    }
}

/// rad or m: how far past a limit an IK answer may be and still count as at it (a solution
/// exactly at a limit comes out a rounding error past it; the grader allows the same).
pub const LIMIT_SLACK: f64 = 1e-6;

/// rad: how near a waypoint the arm must be before the next one is commanded.
const WAYPOINT_TOLERANCE: f64 = 0.02;
/// m: waypoint spacing of a Cartesian move.
const WAYPOINT_STEP: f64 = 0.01;

/// A goal as received: `Some(Some(goal))` to carry out, `Some(None)` when it did not decode
/// (answered with a rejected result here), `None` when the subscription closed.
async fn accept<T>(
    got: Result<Received<T>, Error>,
    chain: &Chain,
    kinematics: &dyn Kinematics,
    last: &Option<JointState>,
    results: &Publisher<MotionResult>,
) -> Option<Option<T>> {
    match got {
        Ok(Received::Message(g)) => Some(Some(g)),
        Ok(Received::Invalid { reason, payload }) => {
            let r = result(chain, kinematics, &goal_id(&payload), MotionStatus::Rejected, reason, &[], last.as_ref());
            results.publish(&r).await;
            Some(None)
        }
        Err(_) => None,
    }
}

/// s the slowest joint takes from the last state to `goal` at its velocity limit (0 when the
/// joints are not known yet, or nothing limits them): a step move is not late before it.
fn travel_time(chain: &Chain, last: &Option<JointState>, goal: &[f64]) -> f64 {
    let Some(now) = last.as_ref().and_then(|s| chain.state_of(&s.name, &s.position).ok()) else { return 0.0 };
    chain
        .joints()
        .iter()
        .zip(now.iter().zip(goal))
        .map(|(j, (a, b))| (b - a).abs() / j.velocity)
        .filter(|t| t.is_finite())
        .fold(0.0, f64::max)
}

/// The start of a timed move, when the goal asks for a positive `duration` and the joints are known.
fn timed_move(duration: &Option<f64>, last: &Option<JointState>, chain: &Chain) -> Option<(Vec<f64>, f64)> {
    let d = duration.filter(|d| d.is_finite() && *d > 0.0)?;
    let s = last.as_ref()?;
    Some((chain.state_of(&s.name, &s.position).ok()?, d))
}

/// The `id` of a goal that did not decode, if its JSON has one.
fn goal_id(payload: &[u8]) -> String {
    std::str::from_utf8(payload)
        .ok()
        .and_then(|t| t.split("\"id\"").nth(1))
        .and_then(|rest| rest.split('"').nth(1))
        .unwrap_or("")
        .to_string()
}

/// Joint waypoints along the straight line from the current tip position to the goal, each
/// by IK from the previous one (so the arm stays on one branch).
fn straight_line(
    chain: &Chain,
    kinematics: &dyn Kinematics,
    g: &PoseGoal,
    current: &[f64],
) -> Result<std::collections::VecDeque<Vec<f64>>, String> {
    let start = kinematics.forward(current)?.translation.vector;
    let end = Vector3::from(g.position);
    let n = (((end - start).norm() / WAYPOINT_STEP).ceil() as usize).max(1);
    let mut out = std::collections::VecDeque::with_capacity(n);
    let mut q = current.to_vec();
    for k in 1..=n {
        let p = start + (end - start) * (k as f64 / n as f64);
        let wp = PoseGoal { position: [p.x, p.y, p.z], cartesian: false, ..g.clone() };
        let r = plan(chain, kinematics, &wp, &q);
        if r.status == MotionStatus::Rejected {
            return Err(format!(
                "the straight line leaves the reachable space at waypoint {k} of {n} ({:.3}, {:.3}, {:.3}): {}",
                p.x, p.y, p.z, r.message
            ));
        }
        q = r.commanded;
        out.push_back(q.clone());
    }
    Ok(out)
}

fn check_fk(chain: &Chain, g: &JointGoal) -> Result<Vec<f64>, String> {
    let q = chain.order(&g.name, &g.position).map_err(|e| e.to_string())?;
    chain.check(&q).map_err(|e| e.to_string())?;
    if let Some((j, v)) = chain.joints().iter().zip(&q).find(|(j, v)| **v < j.lower || **v > j.upper) {
        return Err(format!("joint `{}` = {v} is outside its limits [{}, {}]", j.name, j.lower, j.upper));
    }
    Ok(q)
}

async fn command(commands: &[Publisher<Float64>], q: &[f64]) {
    for (p, v) in commands.iter().zip(q) {
        if let Err(e) = p.put(&Float64 { data: *v }).await {
            tracing::warn!("command: {e}");
        }
    }
}

async fn preempt(
    active: &mut Option<Active>,
    chain: &Chain,
    kinematics: &dyn Kinematics,
    last: &Option<JointState>,
    fk: &Publisher<MotionResult>,
    ik: &Publisher<MotionResult>,
) {
    if let Some(a) = active.take() {
        let r = result(chain, kinematics, &a.id, MotionStatus::Preempted, "replaced by a newer goal".into(), &a.commanded, last.as_ref());
        if a.ik {
            ik.publish(&r).await
        } else {
            fk.publish(&r).await
        };
    }
}

/// A result with FK of the commanded and the measured joints (none from an IK-only node).
fn result(
    chain: &Chain,
    kinematics: &dyn Kinematics,
    id: &str,
    status: MotionStatus,
    message: String,
    commanded: &[f64],
    state: Option<&JointState>,
) -> MotionResult {
    let measured = state.and_then(|s| chain.state_of(&s.name, &s.position).ok()).unwrap_or_default();
    let fk = |q: &[f64]| (q.len() == chain.dof()).then(|| kinematics.forward(q).ok()).flatten();
    let predicted = fk(commanded);
    let reached = fk(&measured);
    MotionResult {
        stamp: state.map_or(0.0, |s| s.stamp),
        id: id.into(),
        status,
        message,
        name: chain.joint_names(),
        commanded: commanded.to_vec(),
        measured,
        predicted: predicted.as_ref().map(pose_msg).unwrap_or_default(),
        reached: reached.as_ref().map(pose_msg).unwrap_or_default(),
        position_error: match (predicted, reached) {
            (Some(p), Some(r)) => (p.translation.vector - r.translation.vector).norm(),
            _ => 0.0,
        },
        time_to_settle: 0.0,
        solutions: vec![],
    }
}

/// A pose message from an isometry.
pub fn pose_msg(iso: &Isometry3<f64>) -> braco_msgs::Pose {
    iso.into()
}

/// `r`, refused for `message`.
pub(crate) fn rejected(mut r: MotionResult, message: String) -> MotionResult {
    r.status = MotionStatus::Rejected;
    r.message = message;
    r
}

/// Solves an IK goal; the result says why when there is no solution.
pub fn solve(chain: &Chain, goal: &PoseGoal, current: &[f64]) -> MotionResult {
    let mut result = MotionResult { id: goal.id.clone(), name: chain.joint_names(), ..Default::default() };
    if goal.tip.as_deref().is_some_and(|t| t != chain.tip_name()) {
        return rejected(
            result,
            format!("tip `{}` is not served; this node solves for `{}`", goal.tip.as_deref().unwrap_or(""), chain.tip_name()),
        );
    }
    if !goal.position.iter().all(|v| v.is_finite()) {
        return rejected(result, format!("the target position {:?} is not finite", goal.position));
    }
    let orientation = match goal.orientation {
        Some([x, y, z, w]) => {
            let n = (x * x + y * y + z * z + w * w).sqrt();
            if !(n > 1e-9 && n.is_finite()) {
                return rejected(result, format!("the orientation [{x}, {y}, {z}, {w}] is not a rotation"));
            }
            Some(UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z)))
        }
        None => None,
    };
    let target = ik::Target { position: Vector3::from(goal.position), orientation };
    // The current joints, if they are the chain's, else its mid-range (a first goal).
    let from = if current.len() == chain.dof() { current.to_vec() } else { chain.mid_limits() };
    let mut solver = ik::Solver::for_chain(chain);
    match solver.solve_all(&target, &from, &ik::NumericalOptions::default()) {
        Ok(mut s) => {
            if let Some(b) = &goal.branch {
                s.sort_by_key(|x| x.branch != Some(b.as_str()));
            }
            let best = &s[0];
            result.message = format!(
                "{}: {} solution(s), the nearest motion first{}{}",
                solver.describe(),
                s.len(),
                best.branch.map(|b| format!("; executing {b}")).unwrap_or_default(),
                best.singular.map(|w| format!(" (singular: {w})")).unwrap_or_default()
            );
            let tip = chain.fk_unchecked(&best.q);
            result.commanded = best.q.to_vec();
            result.predicted = pose_msg(&tip);
            result.position_error = best.position_error;
            result.solutions = s.iter().map(|x| x.q.to_vec()).collect();
            result
        }
        Err(e) => rejected(result, e.to_string()),
    }
}
