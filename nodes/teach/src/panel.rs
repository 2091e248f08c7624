//! The Zenoh side of one arm's panel: what it hears (joint states, goals and results from
//! anyone, the emergency stop, rosout, which nodes are alive) kept as one [`Snapshot`], and
//! what the page asks for, sent on the same keys a Python script uses.
//!
//! | the page | key | message |
//! |---|---|---|
//! | a joint's slider | `P/<controller>/command` | `Float64` |
//! | typed joints, "home", an IK branch | `P/fk/goal` | `JointGoal` |
//! | the same, joints of a trajectory controller | `P/<controller>/command` | `JointTrajectory` (one point) |
//! | "solve" | `P/ik/solve` (service) | `PoseGoal` → `MotionResult` |
//! | "move (ik/goal)" | `P/ik/goal` | `PoseGoal` |
//! | "plan around the scene" (typed joints, or the target) | `P/plan/goal` | `PlanGoal` |
//! | the gripper | `P/<gripper>/command` | `Float64` |
//! | the emergency stop | `P/estop` | `Bool` |

use std::{
    collections::{BTreeMap, BTreeSet, HashMap, VecDeque},
    sync::Arc,
    time::{Duration, Instant},
};

use braco_msgs::{
    topics, Bool, Float64, JointGoal, JointState, JointTrajectory, Log, MotionResult, MotionStatus, PlanGoal, PlanResult, PoseGoal,
};
use braco_runtime::{graph, Client, Listener, Namespace, Node, Publisher};
use parking_lot::Mutex;
use serde::Serialize;
use serde_json::{json, Value};

use crate::arm::{Arm, Refused, TipPose};

/// How many rosout lines the page shows.
const LOG_LINES: usize = 12;

/// A page that has not asked for the state for this long has been closed.
const PAGE_GONE: Duration = Duration::from_secs(3);

/// A motion result, as the page shows it.
#[derive(Debug, Clone, Serialize)]
pub struct ResultInfo {
    /// `fk`, `ik`, or the trajectory controller's name.
    pub kind: String,
    /// The goal's id.
    pub id: String,
    /// `succeeded`, `rejected`, `timed_out`, `preempted`, `aborted`.
    pub status: String,
    /// Why, in words.
    pub message: String,
    /// m, the distance between the tip predicted (or the target) and the tip reached.
    pub position_error: f64,
    /// s, simulated time from the goal to settling.
    pub time_to_settle: f64,
}

/// One line of rosout.
#[derive(Debug, Clone, Serialize)]
pub struct LogLine {
    /// s, simulated.
    pub stamp: f64,
    /// `debug`, `info`, `warn`, `error`.
    pub level: String,
    /// The node that wrote it.
    pub node: String,
    /// What it said.
    pub msg: String,
}

/// Everything the page shows that changes.
#[derive(Debug, Clone, Serialize, Default)]
pub struct Snapshot {
    /// s, simulated time of the last joint state.
    pub stamp: Option<f64>,
    /// rad or m, the chain's joints, root to tip.
    pub position: Option<Vec<f64>>,
    /// rad/s or m/s, the same joints.
    pub velocity: Option<Vec<f64>>,
    /// rad or m, each gripper's finger, by controller.
    pub grippers: BTreeMap<String, f64>,
    /// The tip's pose (FK of `position`).
    pub tip: Option<TipPose>,
    /// Yoshikawa's manipulability at `position`.
    pub manipulability: Option<f64>,
    /// Whether joint states came within the last second (wall time).
    pub moving_data: bool,
    /// The last goal anyone sent (the page, a script): `{kind, id, position, …}`.
    pub last_goal: Option<Value>,
    /// The last result.
    pub last_result: Option<ResultInfo>,
    /// The emergency stop is engaged (the arm's own or the classroom's).
    pub estop: bool,
    /// The last lines of rosout, oldest first.
    pub log: Vec<LogLine>,
    /// The nodes alive under the namespace (their liveliness tokens).
    pub nodes: Vec<String>,
    /// Pages open on this arm (that asked for the state within the last 3 s).
    pub pages: usize,
}

#[derive(Default)]
struct Heard {
    snapshot: Snapshot,
    log: VecDeque<LogLine>,
    nodes: BTreeSet<String>,
    last_states: Option<Instant>,
    /// Every joint's last position, by name (the joints a trajectory names beyond the chain).
    all: BTreeMap<String, f64>,
    /// The last value heard on each of [`topics::estop_keys`], in its order.
    estops: Vec<bool>,
    pages: HashMap<String, Instant>,
}

impl Heard {
    /// Whether either emergency stop is engaged.
    fn estopped(&self) -> bool {
        self.estops.iter().any(|s| *s)
    }
}

/// The page's ways to move the arm (none for a read-only panel).
struct Drive {
    node: Node,
    commands: HashMap<String, Publisher<Float64>>,
    trajectories: HashMap<String, Publisher<JointTrajectory>>,
    fk_goal: Publisher<JointGoal>,
    ik_goal: Publisher<PoseGoal>,
    plan_goal: Publisher<PlanGoal>,
    estop: Publisher<Bool>,
    solve: Client<PoseGoal, MotionResult>,
}

/// One arm's panel.
pub struct Panel {
    arm: Arc<Arm>,
    namespace: Namespace,
    heard: Arc<Mutex<Heard>>,
    drive: Option<Drive>,
    goals: std::sync::atomic::AtomicU64,
    _listeners: Vec<Listener>,
    _nodes: graph::NodeWatch,
}

impl std::fmt::Debug for Panel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Panel").finish_non_exhaustive()
    }
}

/// A failure the page shows: refused before sending, or the network's answer.
#[derive(Debug, thiserror::Error)]
pub enum PanelError {
    /// Refused before anything was sent.
    #[error(transparent)]
    Refused(#[from] Refused),
    /// What the arm's nodes answered, or did not: in words.
    #[error("{0}")]
    Network(String),
    /// Zenoh refused a key or a put.
    #[error(transparent)]
    Runtime(#[from] braco_runtime::Error),
    /// A controller's name that is no key.
    #[error(transparent)]
    Name(#[from] braco_msgs::NameError),
}

/// A plan's result as the page shows it: the error is the measured joints' tip against the
/// path's last waypoint's, unknown (NaN, shown as "–") for a plan that did not run.
fn plan_result_info(r: PlanResult) -> ResultInfo {
    let status = braco_msgs::registry::serde_name(r.status);
    let waypoints = r.path.len();
    let message = if r.status == MotionStatus::Succeeded {
        format!("{waypoints} waypoints, planned in {:.0} ms; {}", r.planning_time * 1e3, r.message)
    } else {
        r.message
    };
    let duration = r.trajectory.points.last().map_or(f64::NAN, |p| p.time_from_start);
    ResultInfo { kind: "plan".into(), id: r.id, status, message, position_error: f64::NAN, time_to_settle: duration }
}

fn result_info(kind: &str, r: MotionResult) -> ResultInfo {
    let status = braco_msgs::registry::serde_name(r.status);
    ResultInfo {
        kind: kind.to_string(),
        id: r.id,
        status,
        message: r.message,
        position_error: r.position_error,
        time_to_settle: r.time_to_settle,
    }
}

impl Panel {
    /// A panel of the arm under `namespace`. `drive`: the page may move it (a node named
    /// `teach` joins the namespace); else it only watches (the teacher's view of a student).
    pub async fn new(session: &zenoh::Session, namespace: Namespace, arm: Arc<Arm>, drive: bool) -> Result<Panel, PanelError> {
        let heard = Arc::new(Mutex::new(Heard::default()));
        let ns = &namespace;
        let mut listeners = Vec::new();

        let (h, a) = (heard.clone(), arm.clone());
        listeners.push(
            Listener::on(session, topics::JOINT_STATES.key(ns), move |_, js: Result<JointState, _>| {
                let Ok(js) = js else { return };
                let mut h = h.lock();
                h.last_states = Some(Instant::now());
                h.all = js.name.iter().cloned().zip(js.position.iter().copied()).collect();
                let snap = &mut h.snapshot;
                snap.stamp = Some(js.stamp);
                if let Some(q) = a.chain_positions(&js.name, &js.position) {
                    snap.tip = Some(a.tip(&q));
                    snap.manipulability = Some(a.manipulability(&q));
                    snap.position = Some(q);
                }
                snap.velocity = a.chain_positions(&js.name, &js.velocity);
                for g in a.grippers() {
                    if let Some(v) = js.name.iter().position(|n| *n == g.joint).and_then(|i| js.position.get(i)) {
                        snap.grippers.insert(g.controller.clone(), *v);
                    }
                }
            })
            .await?,
        );
        let mut results = vec![("fk".to_string(), topics::FK_RESULT.key(ns)), ("ik".to_string(), topics::IK_RESULT.key(ns))];
        for t in arm.trajectories() {
            results.push((t.controller.clone(), topics::trajectory_result(&t.controller)?.key(ns)));
        }
        for (kind, key) in results {
            let h = heard.clone();
            listeners.push(
                Listener::on(session, key, move |_, r: Result<MotionResult, _>| {
                    if let Ok(r) = r {
                        h.lock().snapshot.last_result = Some(result_info(&kind, r));
                    }
                })
                .await?,
            );
        }
        let h = heard.clone();
        listeners.push(
            Listener::on(session, topics::PLAN_RESULT.key(ns), move |_, r: Result<PlanResult, _>| {
                if let Ok(r) = r {
                    h.lock().snapshot.last_result = Some(plan_result_info(r));
                }
            })
            .await?,
        );
        let h = heard.clone();
        listeners.push(
            Listener::on(session, topics::PLAN_GOAL.key(ns), move |_, g: Result<PlanGoal, _>| {
                if let Ok(g) = g {
                    h.lock().snapshot.last_goal =
                        Some(json!({"kind": "plan", "id": g.id, "position": g.position, "target": g.target, "orientation": g.orientation}));
                }
            })
            .await?,
        );
        let h = heard.clone();
        listeners.push(
            Listener::on(session, topics::FK_GOAL.key(ns), move |_, g: Result<JointGoal, _>| {
                if let Ok(g) = g {
                    h.lock().snapshot.last_goal = Some(json!({"kind": "fk", "id": g.id, "position": g.position}));
                }
            })
            .await?,
        );
        let h = heard.clone();
        listeners.push(
            Listener::on(session, topics::IK_GOAL.key(ns), move |_, g: Result<PoseGoal, _>| {
                if let Ok(g) = g {
                    h.lock().snapshot.last_goal =
                        Some(json!({"kind": "ik", "id": g.id, "position": g.position, "orientation": g.orientation}));
                }
            })
            .await?,
        );
        let h = heard.clone();
        listeners.push(
            Listener::on(session, topics::ROSOUT.key(ns), move |_, l: Result<Log, _>| {
                if let Ok(l) = l {
                    let level = braco_msgs::registry::serde_name(l.level);
                    let mut h = h.lock();
                    h.log.push_back(LogLine { stamp: l.stamp, level, node: l.node, msg: l.msg });
                    while h.log.len() > LOG_LINES {
                        h.log.pop_front();
                    }
                }
            })
            .await?,
        );
        // The emergency stops the controller manager obeys: the arm's own and the classroom's.
        let estop_keys = topics::estop_keys(ns);
        heard.lock().estops = vec![false; estop_keys.len()];
        for (i, key) in estop_keys.into_iter().enumerate() {
            let h = heard.clone();
            listeners.push(
                Listener::on(session, key, move |_, b: Result<Bool, _>| {
                    if let Ok(b) = b {
                        h.lock().estops[i] = b.data;
                    }
                })
                .await?,
            );
        }
        // Which nodes are alive: their liveliness tokens.
        let h = heard.clone();
        let nodes = graph::watch_nodes(session, ns, move |node, alive| {
            let mut h = h.lock();
            if alive {
                h.nodes.insert(node);
            } else {
                h.nodes.remove(&node);
            }
        })
        .await?;

        let drive = if drive {
            let node = Node::new(session, &namespace, "teach", braco_runtime::NodeOptions::default()).await?;
            let mut commands = HashMap::new();
            let controllers =
                arm.joints().iter().filter_map(|j| j.controller.clone()).chain(arm.grippers().iter().map(|g| g.controller.clone()));
            for c in controllers {
                let topic = topics::controller_command(&c)?;
                commands.insert(c, node.publisher(&topic).await?);
            }
            let mut trajectories = HashMap::new();
            for t in arm.trajectories() {
                let topic = topics::trajectory_command(&t.controller)?;
                trajectories.insert(t.controller.clone(), node.publisher(&topic).await?);
            }
            Some(Drive {
                trajectories,
                fk_goal: node.publisher(&topics::FK_GOAL).await?,
                ik_goal: node.publisher(&topics::IK_GOAL).await?,
                plan_goal: node.publisher(&topics::PLAN_GOAL).await?,
                estop: node.publisher(&topics::ESTOP).await?,
                solve: node.client(&braco_msgs::services::IK_SOLVE)?,
                commands,
                node,
            })
        } else {
            None
        };
        Ok(Panel { arm, namespace, heard, drive, goals: Default::default(), _listeners: listeners, _nodes: nodes })
    }

    /// The arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// Its namespace.
    pub fn namespace(&self) -> &Namespace {
        &self.namespace
    }

    /// Whether the page may move the arm.
    pub fn drives(&self) -> bool {
        self.drive.is_some()
    }

    /// What the page shows now; `page` names the asking page (one id per tab).
    pub fn snapshot(&self, page: &str) -> Snapshot {
        let mut h = self.heard.lock();
        let now = Instant::now();
        h.pages.insert(page.to_string(), now);
        h.pages.retain(|_, t| now.duration_since(*t) < PAGE_GONE);
        let mut s = h.snapshot.clone();
        s.moving_data = h.last_states.is_some_and(|t| t.elapsed() < Duration::from_secs(1));
        s.estop = h.estopped();
        s.log = h.log.iter().cloned().collect();
        s.nodes = h.nodes.iter().filter(|n| *n != "teach").cloned().collect();
        s.pages = h.pages.len();
        s
    }

    fn drive(&self) -> Result<&Drive, Refused> {
        self.drive.as_ref().ok_or_else(|| Refused::ReadOnly { namespace: self.namespace.to_string() })
    }

    fn next_id(&self, what: &str) -> String {
        format!("teach-{what}-{}", self.goals.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1)
    }

    /// The emergency stop engaged refuses commands (the controller manager would too, on
    /// rosout; the page says it at once).
    fn not_stopped(&self) -> Result<(), PanelError> {
        if self.heard.lock().estopped() {
            return Err(PanelError::Network(
                "the emergency stop is engaged: the arm holds where it is and takes no command until it is released".into(),
            ));
        }
        Ok(())
    }

    /// One joint's slider: `P/<controller>/command`.
    pub async fn set_joint(&self, joint: &str, value: f64) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        let (i, j) = self.arm.joint(joint)?;
        self.arm.check_value(j, value)?;
        if j.controller.is_none() && j.trajectory.is_some() {
            let from = self.positions()?;
            let mut to = from.clone();
            to[i] = value;
            return self.send_trajectories(drive, &from, &to).await;
        }
        let controller = j.controller.clone().ok_or_else(|| Refused::NoController { joint: joint.to_string() })?;
        self.not_stopped()?;
        let p = &drive.commands[&controller];
        p.put(&Float64 { data: value }).await?;
        Ok(json!({"sent": p.key(), "data": value}))
    }

    /// The chain's measured joints.
    fn positions(&self) -> Result<Vec<f64>, PanelError> {
        self.heard.lock().snapshot.position.clone().ok_or_else(|| {
            PanelError::Network(format!("no joint states on {} yet: is the robot running?", topics::JOINT_STATES.key(&self.namespace)))
        })
    }

    /// A move of joints that trajectory controllers drive: one point per controller, timed
    /// at half the joints' velocity limits ([`Arm::trajectories_to`]).
    async fn send_trajectories(&self, drive: &Drive, from: &[f64], to: &[f64]) -> Result<Value, PanelError> {
        self.not_stopped()?;
        let others = {
            let h = self.heard.lock();
            h.all.clone()
        };
        let mut sent = Vec::new();
        for (controller, t) in self.arm.trajectories_to(from, to, &|name| others.get(name).copied()) {
            let p = &drive.trajectories[&controller];
            p.put(&t).await?;
            sent.push(p.key().to_string());
        }
        Ok(json!({"sent": sent.join(", "), "id": "trajectory", "position": to}))
    }

    /// Typed joints, "home" or an IK branch: `P/fk/goal`.
    pub async fn move_joints(&self, q: &[f64], what: &str) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        self.arm.check_joints(q)?;
        // Joints without a position controller: the trajectory controllers carry the move
        // (fk/goal needs a position controller per joint, as braco's kinematics node does).
        if let Some(j) = self.arm.joints().iter().find(|j| j.controller.is_none()) {
            if self.arm.joints().iter().any(|j| j.controller.is_none() && j.trajectory.is_none())
                || self.arm.joints().iter().any(|j| j.controller.is_some())
            {
                return Err(Refused::NoController { joint: j.name.clone() }.into());
            }
            let from = self.positions()?;
            return self.send_trajectories(drive, &from, q).await;
        }
        self.not_stopped()?;
        let id = self.next_id(what);
        let goal = JointGoal { id: id.clone(), name: Vec::new(), position: q.to_vec(), duration: None };
        drive.fk_goal.put(&goal).await?;
        Ok(json!({"sent": drive.fk_goal.key(), "id": id, "position": q}))
    }

    /// "home": every joint at 0 (or its limit nearest 0).
    pub async fn home(&self) -> Result<Value, PanelError> {
        let q = self.arm.home();
        self.move_joints(&q, "home").await
    }

    /// "solve": every IK branch from `P/ik/solve`, each with its FK check (braco's FK of the
    /// branch's joints, and its distance to the target).
    pub async fn solve(&self, position: [f64; 3], orientation: Option<[f64; 4]>) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        check_target(&position)?;
        let goal = PoseGoal { id: self.next_id("solve"), position, orientation, ..Default::default() };
        let r = drive.solve.call(&goal, Duration::from_secs(10)).await.map_err(|e| match e {
            braco_runtime::Error::Timeout { .. } => PanelError::Network(format!(
                "no answer from {} within 10 s: is the kinematics node running (`braco node list`)?",
                drive.solve.key()
            )),
            e => e.into(),
        })?;
        if r.status != MotionStatus::Succeeded && r.solutions.is_empty() {
            return Err(PanelError::Network(format!("no IK solution: {}", r.message)));
        }
        let solutions: Vec<Value> = r
            .solutions
            .iter()
            .map(|q| {
                let tip = self.arm.tip(q);
                json!({"position": q, "fk": tip.position, "fk_error": self.arm.fk_distance(q, &position), "within_limits": self.arm.check_joints(q).is_ok()})
            })
            .collect();
        Ok(json!({"solutions": solutions, "message": r.message, "solver": self.arm.solver()}))
    }

    /// "move (ik/goal)": the target to whatever IK node listens (braco's, or a student's).
    pub async fn move_to(&self, position: [f64; 3], orientation: Option<[f64; 4]>) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        check_target(&position)?;
        self.not_stopped()?;
        let id = self.next_id("ik");
        drive.ik_goal.put(&PoseGoal { id: id.clone(), position, orientation, ..Default::default() }).await?;
        Ok(json!({"sent": drive.ik_goal.key(), "id": id}))
    }

    /// "plan around the scene": a path around the scene's obstacles to joint positions (`q`)
    /// or a tip target, planned and carried out by the kinematics node (`P/plan/goal`; its
    /// `P/plan/result` says how it went, or which bodies block the goal).
    pub async fn plan(&self, goal: PlanTo) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        let (position, target, orientation) = match goal {
            PlanTo::Joints(q) => {
                self.arm.check_joints(&q)?;
                (q, None, None)
            }
            PlanTo::Target(p, o) => {
                check_target(&p)?;
                (Vec::new(), Some(p), o)
            }
        };
        self.not_stopped()?;
        let id = self.next_id("plan");
        let goal = PlanGoal { id: id.clone(), position, target, orientation, ..Default::default() };
        drive.plan_goal.put(&goal).await?;
        Ok(json!({"sent": drive.plan_goal.key(), "id": id}))
    }

    /// The gripper: `P/<gripper>/command`.
    pub async fn gripper(&self, controller: &str, value: f64) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        self.arm.check_gripper(controller, value)?;
        self.not_stopped()?;
        let p = &drive.commands[controller];
        p.put(&Float64 { data: value }).await?;
        Ok(json!({"sent": p.key(), "data": value}))
    }

    /// The emergency stop: `P/estop`.
    pub async fn estop(&self, engaged: bool) -> Result<Value, PanelError> {
        let drive = self.drive()?;
        drive.estop.put(&Bool { data: engaged }).await?;
        drive
            .node
            .log(
                if engaged { braco_msgs::LogLevel::Warn } else { braco_msgs::LogLevel::Info },
                drive.estop.key(),
                if engaged { "the teach page engaged the emergency stop" } else { "the teach page released the emergency stop" },
            )
            .await;
        Ok(json!({"sent": drive.estop.key(), "data": engaged}))
    }
}

/// Where the page asks a plan to go.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanTo {
    /// Joint positions, chain order, rad or m.
    Joints(Vec<f64>),
    /// A tip position, m, world frame, and its orientation `[x, y, z, w]` if given.
    Target([f64; 3], Option<[f64; 4]>),
}

fn check_target(p: &[f64; 3]) -> Result<(), Refused> {
    for (axis, v) in ["x", "y", "z"].iter().zip(p) {
        if !v.is_finite() {
            return Err(Refused::NotANumber { what: format!("target {axis}"), value: v.to_string() });
        }
    }
    Ok(())
}
