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
//!
//! With a [`World`] (the scene, the floor at least), goals avoid collisions: an IK answer in
//! collision is passed over for the next one, a goal in collision is refused naming the two
//! bodies, and a motion whose straight joint-space path is blocked is planned around
//! (`braco-planning`) and carried out as a timed trajectory. `P/plan/goal` plans and carries
//! out a plan and reports on `P/plan/result`.

use std::sync::Arc;

use braco_kinematics::{ik, Chain};
use braco_msgs::{topics, Float64, JointGoal, JointState, MotionResult, MotionStatus, PlanGoal, PlanResult, PoseGoal};
use braco_planning::timing::{self, TimedPoint};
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

mod world;

pub use world::{object_from_msg, RouteError, SceneChangeError, World};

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
    /// The scene goals avoid, and `P/plan/goal` plans in (none: goals move straight, and
    /// there are no plan goals).
    pub world: Option<Arc<World>>,
}

impl Default for MotionConfig {
    /// What `braco launch` and a student's Rust node both use: settled when every joint is
    /// within 2e-4 rad of its command and slower than 5e-3 rad/s, timed out 10 s of simulated
    /// time after the move itself; both kinds of goal taken; no controllers (give them); no
    /// scene.
    fn default() -> Self {
        MotionConfig {
            controllers: Vec::new(),
            tolerance: 2e-4,
            settle_velocity: 5e-3,
            timeout: 10.0,
            fk_goals: true,
            ik_goals: true,
            world: None,
        }
    }
}

/// Which goal a motion carries out, and so where its result goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Fk,
    Ik,
    Plan,
}

struct Active {
    id: String,
    kind: Kind,
    /// A planned move: the timed points, from `started`.
    trajectory: Option<Vec<TimedPoint>>,
    /// A plan goal: its result so far (the plan), completed when the motion ends.
    plan: Option<PlanResult>,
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
    let motion = MotionNode::new(node, chain, kinematics, config).await?;
    Ok(tokio::spawn(motion.run()))
}

/// Whether the node goes on after a message (`Break`: its input closed, it stops).
type Flow = std::ops::ControlFlow<()>;

/// The motion goals' node: [`MotionNode::new`] declares its keys; a goal
/// ([`MotionNode::fk_goal`], [`MotionNode::ik_goal`], [`MotionNode::plan_goal`]) replaces the
/// motion under way, and each joint state ([`MotionNode::state`]) moves it on and ends it;
/// [`MotionNode::run`] takes them in arrival order.
pub struct MotionNode {
    chain: Arc<Chain>,
    kinematics: Arc<dyn Kinematics>,
    config: MotionConfig,
    /// Each joint's position controller's `command`, chain order.
    commands: Vec<Publisher<Float64>>,
    results: Results,
    fk_goals: Option<braco_runtime::Subscriber<JointGoal>>,
    ik_goals: Option<braco_runtime::Subscriber<PoseGoal>>,
    plan_goals: Option<braco_runtime::Subscriber<PlanGoal>>,
    states: braco_runtime::Subscriber<JointState>,
    /// The motion under way.
    active: Option<Active>,
    /// The latest joint state.
    last: Option<JointState>,
}

impl std::fmt::Debug for MotionNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MotionNode").field("controllers", &self.config.controllers).finish_non_exhaustive()
    }
}

impl MotionNode {
    /// Goals for `chain` through `config.controllers`, on `node`'s keys.
    pub async fn new(node: Node, chain: Arc<Chain>, kinematics: Arc<dyn Kinematics>, config: MotionConfig) -> Result<Self, Error> {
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
        let fk_goals = if config.fk_goals { Some(node.subscriber(&topics::FK_GOAL, Queue::Fifo(16)).await?) } else { None };
        let ik_goals = if config.ik_goals { Some(node.subscriber(&topics::IK_GOAL, Queue::Fifo(16)).await?) } else { None };
        let states = node.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await?;
        let fk_result = node.publisher(&topics::FK_RESULT).await?;
        let ik_result = node.publisher(&topics::IK_RESULT).await?;
        let plan_goals = if config.world.is_some() { Some(node.subscriber(&topics::PLAN_GOAL, Queue::Fifo(16)).await?) } else { None };
        let plan_result = node.publisher(&topics::PLAN_RESULT).await?;
        let results = Results { fk: fk_result, ik: ik_result, plan: plan_result };
        Ok(MotionNode { chain, kinematics, config, commands, results, fk_goals, ik_goals, plan_goals, states, active: None, last: None })
    }

    /// Takes goals and joint states in arrival order until one of its inputs closes.
    pub async fn run(mut self) {
        loop {
            let flow = tokio::select! {
                g = next_goal(&mut self.fk_goals) => self.fk_goal(g).await,
                g = next_goal(&mut self.ik_goals) => self.ik_goal(g).await,
                g = next_goal(&mut self.plan_goals) => self.plan_goal(g).await,
                s = self.states.recv() => self.state(s).await,
            };
            if flow.is_break() {
                return;
            }
        }
    }

    /// An FK goal: the joints it names, checked, moved to (around the scene, when there is one).
    pub async fn fk_goal(&mut self, got: Result<Received<JointGoal>, Error>) -> Flow {
        let g = match accept(got, &self.chain, &*self.kinematics, &self.last, &self.results.fk).await {
            Some(Some(g)) => g,
            Some(None) => return Flow::Continue(()),
            None => return Flow::Break(()),
        };
        preempt(&mut self.active, &self.chain, &*self.kinematics, &self.last, &self.results).await;
        let current = self.last.as_ref().and_then(|s| self.chain.state_of(&s.name, &s.position).ok());
        match check_fk(&self.chain, &g)
            .and_then(|q| self.kinematics.forward(&q).map(|_| q))
            .and_then(|q| around(&self.config, &self.chain, current.as_deref(), &q).map(|t| (q, t)))
        {
            Ok((q, trajectory)) => {
                let timed = if trajectory.is_some() { None } else { timed_move(&g.duration, &self.last, &self.chain) };
                if timed.is_none() && trajectory.is_none() {
                    command(&self.commands, &q).await;
                }
                let duration = moving_time(&trajectory, &timed, || travel_time(&self.chain, &self.last, &q));
                self.active = Some(Active {
                    id: g.id,
                    kind: Kind::Fk,
                    trajectory,
                    plan: None,
                    waypoints: Default::default(),
                    commanded: q,
                    target: None,
                    duration,
                    timed,
                    started: self.last.as_ref().map_or(0.0, |s| s.stamp),
                    solutions: vec![],
                });
            }
            Err(message) => {
                let r = result(&self.chain, &*self.kinematics, &g.id, MotionStatus::Rejected, message, &[], self.last.as_ref());
                self.results.fk.publish(&r).await;
            }
        }
        Flow::Continue(())
    }

    /// An IK goal: the IK branch nearest the arm that is free of the scene, or a straight line.
    pub async fn ik_goal(&mut self, got: Result<Received<PoseGoal>, Error>) -> Flow {
        let g = match accept(got, &self.chain, &*self.kinematics, &self.last, &self.results.ik).await {
            Some(Some(g)) => g,
            Some(None) => return Flow::Continue(()),
            None => return Flow::Break(()),
        };
        preempt(&mut self.active, &self.chain, &*self.kinematics, &self.last, &self.results).await;
        let known = self.last.as_ref().and_then(|s| self.chain.state_of(&s.name, &s.position).ok());
        let current = known.clone().unwrap_or_else(|| self.chain.mid_limits());
        let mut r = plan(&self.chain, &*self.kinematics, &g, &current);
        let mut trajectory = None;
        if let (Some(world), false, false) = (&self.config.world, g.cartesian, r.status == MotionStatus::Rejected) {
            match free_solution(world, &self.chain, &r.solutions) {
                Ok(q) => {
                    if q != r.commanded {
                        r.commanded = q;
                        if let Ok(tip) = self.kinematics.forward(&r.commanded) {
                            r.predicted = pose_msg(&tip);
                            r.position_error = (tip.translation.vector - Vector3::from(g.position)).norm();
                        }
                    }
                    match around(&self.config, &self.chain, known.as_deref(), &r.commanded) {
                        Ok(t) => trajectory = t,
                        Err(reason) => {
                            r.status = MotionStatus::Rejected;
                            r.message = reason;
                        }
                    }
                }
                Err(reason) => {
                    r.status = MotionStatus::Rejected;
                    r.message = reason;
                }
            }
        }
        let mut waypoints = std::collections::VecDeque::new();
        if g.cartesian && r.status != MotionStatus::Rejected {
            match straight_line(&self.chain, &*self.kinematics, &g, &current) {
                Ok(w) => waypoints = w,
                Err(reason) => {
                    r.status = MotionStatus::Rejected;
                    r.message = reason;
                }
            }
        }
        if r.status == MotionStatus::Rejected {
            let mut r = r;
            r.stamp = self.last.as_ref().map_or(0.0, |s| s.stamp);
            if let Some(s) = &self.last {
                r.measured = self.chain.state_of(&s.name, &s.position).unwrap_or_default();
            }
            self.results.ik.publish(&r).await;
        } else {
            let first = waypoints.pop_front().unwrap_or_else(|| r.commanded.clone());
            let timed = if g.cartesian || trajectory.is_some() { None } else { timed_move(&g.duration, &self.last, &self.chain) };
            if timed.is_none() && trajectory.is_none() {
                command(&self.commands, &first).await;
            }
            let duration = moving_time(&trajectory, &timed, || travel_time(&self.chain, &self.last, &r.commanded));
            self.active = Some(Active {
                id: g.id,
                kind: Kind::Ik,
                trajectory,
                plan: None,
                waypoints,
                duration,
                timed,
                commanded: if g.cartesian { first } else { r.commanded.clone() },
                target: Some(Vector3::from(g.position)),
                started: self.last.as_ref().map_or(0.0, |s| s.stamp),
                solutions: r.solutions,
            });
        }
        Flow::Continue(())
    }

    /// A plan goal: a path around the scene from where the arm is, carried out as timed.
    pub async fn plan_goal(&mut self, got: Result<Received<PlanGoal>, Error>) -> Flow {
        let g: PlanGoal = match got {
            Ok(Received::Message(g)) => g,
            Ok(Received::Invalid { reason, payload }) => {
                let r = PlanResult {
                    id: goal_id(&payload),
                    status: MotionStatus::Rejected,
                    message: reason,
                    name: self.chain.joint_names(),
                    ..Default::default()
                };
                self.results.plan.publish(&r).await;
                return Flow::Continue(());
            }
            Err(_) => return Flow::Break(()),
        };
        preempt(&mut self.active, &self.chain, &*self.kinematics, &self.last, &self.results).await;
        let Some(world) = &self.config.world else { return Flow::Continue(()) };
        let Some((s, current)) = self.last.as_ref().and_then(|s| self.chain.state_of(&s.name, &s.position).ok().map(|q| (s, q))) else {
            let r = PlanResult {
                id: g.id,
                status: MotionStatus::Rejected,
                message: "no joint state yet: the arm's joints are not known".into(),
                name: self.chain.joint_names(),
                ..Default::default()
            };
            self.results.plan.publish(&r).await;
            return Flow::Continue(());
        };
        if !g.start.is_empty() {
            let r = PlanResult {
                id: g.id,
                stamp: s.stamp,
                status: MotionStatus::Rejected,
                message: "a plan goal starts where the arm is: leave `start` out (the `plan` service takes one)".into(),
                name: self.chain.joint_names(),
                measured: current,
                ..Default::default()
            };
            self.results.plan.publish(&r).await;
            return Flow::Continue(());
        }
        let (mut r, timed) = world.plan(&self.chain, &g, &current);
        r.stamp = s.stamp;
        if r.status == MotionStatus::Rejected {
            r.measured = current;
            self.results.plan.publish(&r).await;
            return Flow::Continue(());
        }
        let goal = r.path.last().cloned().unwrap_or_default();
        let duration = timed.last().map_or(0.0, |p| p.time_from_start);
        self.active = Some(Active {
            id: g.id,
            kind: Kind::Plan,
            trajectory: Some(timed),
            plan: Some(r),
            waypoints: Default::default(),
            commanded: goal,
            target: None,
            duration,
            timed: None,
            started: s.stamp,
            solutions: vec![],
        });
        Flow::Continue(())
    }

    /// A joint state: the motion under way moves on (the next set-point or waypoint), and
    /// ends once the arm settled at its goal or the goal timed out.
    pub async fn state(&mut self, got: Result<JointState, Error>) -> Flow {
        let Ok(s) = got else { return Flow::Break(()) };
        if let Some(a) = &mut self.active {
            if let Ok(q) = self.chain.state_of(&s.name, &s.position) {
                // A planned move: the setpoint follows the timed path.
                if let Some(points) = &a.trajectory {
                    let t = s.stamp - a.started;
                    command(&self.commands, &timing::sample(points, t)).await;
                    if t < a.duration {
                        self.last = Some(s);
                        return Flow::Continue(());
                    }
                    a.trajectory = None;
                }
                // A timed move: the setpoint follows a cubic from start to goal.
                if let Some((from, duration)) = &a.timed {
                    let tau = ((s.stamp - a.started) / duration).clamp(0.0, 1.0);
                    let blend = tau * tau * (3.0 - 2.0 * tau);
                    let set: Vec<f64> = from.iter().zip(&a.commanded).map(|(f, c)| f + (c - f) * blend).collect();
                    command(&self.commands, &set).await;
                    if tau < 1.0 {
                        self.last = Some(s);
                        return Flow::Continue(());
                    }
                    a.timed = None;
                }
                // A Cartesian move: on to the next waypoint once near this one.
                if !a.waypoints.is_empty() && q.iter().zip(&a.commanded).all(|(x, c)| (x - c).abs() <= WAYPOINT_TOLERANCE) {
                    if let Some(next) = a.waypoints.pop_front() {
                        command(&self.commands, &next).await;
                        a.commanded = next;
                    }
                    self.last = Some(s);
                    return Flow::Continue(());
                }
                // The set-point again, with every state: a command lost on the way
                // (sent before the controller's subscription was known, or to a
                // controller manager that was restarted since) is made good.
                command(&self.commands, &a.commanded).await;
                let v = self.chain.state_of(&s.name, &s.velocity).unwrap_or_else(|_| vec![0.0; q.len()]);
                let there = q.iter().zip(&a.commanded).all(|(x, c)| (x - c).abs() <= self.config.tolerance)
                    && v.iter().all(|w| w.abs() <= self.config.settle_velocity);
                let late = s.stamp - a.started > self.config.timeout + a.duration;
                if there || late {
                    let (status, message) = if there {
                        (MotionStatus::Succeeded, String::new())
                    } else {
                        (
                            MotionStatus::TimedOut,
                            format!("not within {} of the goal after {:.1} s", self.config.tolerance, self.config.timeout + a.duration),
                        )
                    };
                    let mut r = result(&self.chain, &*self.kinematics, &a.id, status, message, &a.commanded, Some(&s));
                    r.time_to_settle = s.stamp - a.started;
                    r.solutions = a.solutions.clone();
                    if let Some(t) = a.target {
                        let p = r.reached.position;
                        r.position_error = (Vector3::new(p.x, p.y, p.z) - t).norm();
                    }
                    if let Some(a) = self.active.take() {
                        self.results.publish(a, r).await;
                    }
                }
            }
        }
        self.last = Some(s);
        Flow::Continue(())
    }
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

/// Where the results of each kind of goal go.
struct Results {
    fk: Publisher<MotionResult>,
    ik: Publisher<MotionResult>,
    plan: Publisher<PlanResult>,
}

impl Results {
    /// The end of `a` as its kind reports it: a `MotionResult` on `fk/result` or `ik/result`;
    /// for a plan goal, its `PlanResult` with the motion's status and the measured joints.
    async fn publish(&self, a: Active, r: MotionResult) {
        match a.kind {
            Kind::Fk => self.fk.publish(&r).await,
            Kind::Ik => self.ik.publish(&r).await,
            Kind::Plan => {
                let mut p = a.plan.unwrap_or_default();
                p.stamp = r.stamp;
                p.status = r.status;
                if !r.message.is_empty() {
                    p.message = r.message;
                }
                p.measured = r.measured;
                self.plan.publish(&p).await
            }
        }
    }
}

async fn preempt(active: &mut Option<Active>, chain: &Chain, kinematics: &dyn Kinematics, last: &Option<JointState>, results: &Results) {
    if let Some(a) = active.take() {
        let r = result(chain, kinematics, &a.id, MotionStatus::Preempted, "replaced by a newer goal".into(), &a.commanded, last.as_ref());
        results.publish(a, r).await;
    }
}

/// The first IK answer within the joint limits at which the arm is free; or why none is.
fn free_solution(world: &World, chain: &Chain, solutions: &[Vec<f64>]) -> Result<Vec<f64>, String> {
    let within: Vec<&Vec<f64>> = solutions.iter().filter(|q| q.len() == chain.dof() && chain.within_limits(q, LIMIT_SLACK)).collect();
    let mut first = None;
    for q in &within {
        match world.contact(q) {
            None => return Ok(q.to_vec()),
            Some(c) => {
                first.get_or_insert(c);
            }
        }
    }
    Err(match first {
        Some(c) => format!("every one of the {} IK answers within the limits collides; the nearest: {c}", within.len()),
        None => "no IK answer is within the joint limits".into(),
    })
}

/// With a scene: the goal refused when the arm would collide there, and a timed path around
/// the scene when the straight joint-space motion to it is blocked ([`World::route`]); none
/// when it is free, when the joints are not known yet, or when there is no scene.
fn around(config: &MotionConfig, chain: &Chain, current: Option<&[f64]>, goal: &[f64]) -> Result<Option<Vec<TimedPoint>>, String> {
    let Some(world) = &config.world else { return Ok(None) };
    match current {
        Some(current) => world.route(chain, current, goal).map_err(|e| e.to_string()),
        None => world.contact(goal).map_or(Ok(None), |c| Err(RouteError::GoalInCollision(c).to_string())),
    }
}

/// s the move itself takes: a planned trajectory's, a timed move's, or a step's travel time.
fn moving_time(trajectory: &Option<Vec<TimedPoint>>, timed: &Option<(Vec<f64>, f64)>, step: impl FnOnce() -> f64) -> f64 {
    match (trajectory, timed) {
        (Some(t), _) => t.last().map_or(0.0, |p| p.time_from_start),
        (None, Some(t)) => t.1,
        (None, None) => step(),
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
