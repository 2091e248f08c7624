//! The `controller_manager` node: [`ControllerManager`] over Zenoh.
//!
//! - subscribes `P/hardware/state` (the newest only); answers each with `P/hardware/effort` (same stamp, so the
//!   simulator's lockstep counts it), and with `P/hardware/position` first when a
//!   `position_controllers/JointPositionController` runs;
//! - publishes `P/joint_states` at the joint_state_controller's `publish_rate`, and
//!   `P/<controller>/state` every 10 updates;
//! - subscribes `P/<controller>/command` (Float64; a bare JSON number works); a NaN or a
//!   payload that does not decode is reported on `rosout` and dropped;
//! - parameters `<controller>/pid/p`, `…/i`, `…/d` change the gains live;
//! - publishes `P/<controller>/step_response` for every new position command, once the joint
//!   settles (rise time, overshoot, settling time, steady-state error);
//! - a trajectory controller subscribes `P/<controller>/command` (JointTrajectory),
//!   publishes how each ended on `P/<controller>/result` (MotionResult), and every 10
//!   updates one `P/<controller>/state` per joint (desired and actual position);
//! - obeys the emergency stops [`topics::estop_keys`](braco_msgs::topics::estop_keys): the classroom's (or the run's) and the arm's
//!   own `P/estop` (Bool, `true` stops, `false` releases; stopped while either is `true`):
//!   see [`ControllerManager::set_estop`].

use std::sync::Arc;

use braco_msgs::{topics, Float64, JointEfforts, JointState, JointTrajectory, LogLevel, MotionResult, MotionStatus};
use braco_robot::Robot;
use braco_runtime::{in_range, Error, Node, Param, Publisher, Queue, Subscriber};
use tokio::sync::{mpsc, watch};

use crate::{config::ControllerConfig, ControllerManager, Output};

/// Starts the controller manager; it runs until the returned task is aborted.
pub async fn spawn(
    node: Node,
    robot: Arc<Robot>,
    config: ControllerConfig,
    gravity: [f64; 3],
) -> Result<tokio::task::JoinHandle<()>, Error> {
    let manager = ControllerManagerNode::new(node, robot, config, gravity).await?;
    Ok(tokio::spawn(manager.run()))
}

/// What the node publishes, besides `hardware/effort`.
struct Outputs {
    /// `hardware/position`, only when a `position_controllers/*` controller runs.
    positions: Option<Publisher<braco_msgs::JointPositions>>,
    joint_states: Publisher<JointState>,
    /// `P/<controller>/state`, by controller.
    states: Vec<(String, Publisher<braco_msgs::JointControllerState>)>,
    /// `P/<controller>/step_response`, by controller.
    step_responses: Vec<(String, Publisher<braco_msgs::StepResponse>)>,
    /// `P/<controller>/result` of trajectory controllers and grippers, by controller.
    results: Vec<(String, Publisher<MotionResult>)>,
}

/// The controller manager node: [`ControllerManagerNode::new`] declares its keys and
/// parameters, [`ControllerManagerNode::turn`] answers one `hardware/state` (the e-stops,
/// commands, trajectories and gains that came before it, then the update and what it
/// publishes), [`ControllerManagerNode::run`] turns until the state subscription ends.
pub struct ControllerManagerNode {
    node: Node,
    manager: ControllerManager,
    /// The newest state only: a controller answers the arm as it is now. A queue of states
    /// let a busy machine put the answers a second behind the arm (the PIDs then drive it
    /// into oscillation); the simulator waits for the answers instead (`max_control_delay`).
    states: Subscriber<JointState>,
    efforts: Publisher<JointEfforts>,
    out: Outputs,
    /// Float64 commands, by controller, from one forwarding task per command key.
    commands: mpsc::Receiver<(String, f64)>,
    trajectories: mpsc::Receiver<(String, JointTrajectory)>,
    /// Each emergency stop's latest word (`true` stops).
    estops: watch::Receiver<Vec<bool>>,
    /// `<controller>/pid/{p,i,d}`, live.
    gains: Vec<(String, [Param<f64>; 3])>,
    /// Whether the efforts have a listener; assumed at first, so that only a change is logged.
    delivering: bool,
    /// The forwarding tasks, ended with the node.
    _forwarders: Vec<tokio::task::JoinHandle<()>>,
}

impl std::fmt::Debug for ControllerManagerNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerManagerNode").field("node", &self.node.name()).finish_non_exhaustive()
    }
}

/// Forwards what `sub` receives to `tx`, as `into` makes it, tagged with `name`, until either
/// side closes.
fn forward<T: braco_msgs::Message, U: Send + 'static>(
    mut sub: Subscriber<T>,
    name: String,
    tx: mpsc::Sender<(String, U)>,
    into: fn(T) -> U,
) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        while let Ok(msg) = sub.recv().await {
            if tx.send((name.clone(), into(msg))).await.is_err() {
                return;
            }
        }
    })
}

impl ControllerManagerNode {
    /// The controllers of `config` for `robot`, with every key and parameter declared.
    pub async fn new(node: Node, robot: Arc<Robot>, config: ControllerConfig, gravity: [f64; 3]) -> Result<Self, Error> {
        let manager = ControllerManager::new(&robot, &config, gravity.into())
            .map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?;
        let states = node.subscriber(&topics::HARDWARE_STATE, Queue::KeepLast(1)).await?;
        let efforts = node.publisher(&topics::HARDWARE_EFFORT).await?;
        let positions = match manager.uses_position_interface() {
            true => Some(node.publisher(&topics::HARDWARE_POSITION).await?),
            false => None,
        };
        let mut out = Outputs {
            positions,
            joint_states: node.publisher(&topics::JOINT_STATES).await?,
            states: vec![],
            step_responses: vec![],
            results: vec![],
        };
        let mut forwarders = Vec::new();
        let (tx, commands) = mpsc::channel::<(String, f64)>(1024);
        let mut gains = Vec::new();
        for name in manager.commandable() {
            let sub = node.subscriber(&topics::controller_command(&name)?, Queue::Fifo(64)).await?;
            forwarders.push(forward(sub, name.clone(), tx.clone(), |c: Float64| c.data));
            out.states.push((name.clone(), node.publisher(&topics::controller_state(&name)?).await?));
            out.step_responses.push((name.clone(), node.publisher(&topics::controller_step_response(&name)?).await?));
            let g = manager.gains(&name).unwrap_or_default();
            let p = |leaf: &str, v: f64, what: &str| node.declare_param(&format!("{name}/pid/{leaf}"), v, what, in_range(-1e9, 1e9));
            gains.push((name.clone(), [p("p", g.p, "proportional gain")?, p("i", g.i, "integral gain")?, p("d", g.d, "derivative gain")?]));
        }
        let (ttx, trajectories) = mpsc::channel::<(String, JointTrajectory)>(64);
        for name in manager.trajectory_controllers() {
            let sub = node.subscriber(&topics::trajectory_command(&name)?, Queue::Fifo(16)).await?;
            forwarders.push(forward(sub, name.clone(), ttx.clone(), |t| t));
            out.results.push((name.clone(), node.publisher(&topics::trajectory_result(&name)?).await?));
            out.states.push((name.clone(), node.publisher(&topics::controller_state(&name)?).await?));
        }
        // A gripper takes a Float64 command (above) and answers each with a result.
        for name in manager.grippers() {
            out.results.push((name.clone(), node.publisher(&topics::trajectory_result(&name)?).await?));
        }
        // The emergency stops, one outside the node's namespace: plain subscriptions to their
        // keys; the arm is stopped while either says so.
        let keys = topics::estop_keys(node.namespace());
        let (estop_tx, estops) = watch::channel(vec![false; keys.len()]);
        let estop_tx = Arc::new(estop_tx);
        for (i, key) in keys.into_iter().enumerate() {
            let mut estop_sub = node.subscriber_at::<braco_msgs::Bool>(key, Queue::Fifo(16)).await?;
            let tx = estop_tx.clone();
            forwarders.push(tokio::spawn(async move {
                while let Ok(b) = estop_sub.recv().await {
                    tx.send_modify(|v| v[i] = b.data);
                }
            }));
        }
        Ok(ControllerManagerNode {
            node,
            manager,
            states,
            efforts,
            out,
            commands,
            trajectories,
            estops,
            gains,
            delivering: true,
            _forwarders: forwarders,
        })
    }

    /// Answers every `hardware/state` until its subscription ends.
    pub async fn run(mut self) {
        while let Ok(state) = self.states.recv().await {
            self.turn(&state).await;
        }
    }

    /// One answer to `state`: what came since the last one, the update, what it publishes.
    pub async fn turn(&mut self, state: &JointState) {
        self.take_estop().await;
        self.take_commands(state.stamp).await;
        self.take_gains().await;
        self.watch_listener().await;
        match self.manager.update(state) {
            Ok(out) => self.publish(state, out).await,
            Err(e) => self.node.report_bad_input(self.states.key(), &e).await,
        }
    }

    /// Stops or releases the arm when the emergency stops changed, and says so.
    async fn take_estop(&mut self) {
        let stop = self.estops.borrow().iter().any(|s| *s);
        if stop == self.manager.estop() {
            return;
        }
        self.manager.set_estop(stop);
        let (level, what) = if stop {
            (LogLevel::Warn, "emergency stop: every joint holds where it is; commands are refused")
        } else {
            (LogLevel::Info, "emergency stop released: commands are taken again")
        };
        self.node.log(level, "estop", what).await;
    }

    /// The commands and trajectories that came; a refused one is reported (a trajectory's
    /// refusal also on its result key, stamped `stamp`).
    async fn take_commands(&mut self, stamp: f64) {
        while let Ok((name, value)) = self.commands.try_recv() {
            if let Err(e) = self.manager.set_command(&name, value) {
                report_command(&self.node, &name, &e).await;
            }
        }
        while let Ok((name, t)) = self.trajectories.try_recv() {
            if let Err(e) = self.manager.set_trajectory(&name, t) {
                report_command(&self.node, &name, &e).await;
                if let Some(p) = of(&self.out.results, &name) {
                    let r = MotionResult { stamp, status: MotionStatus::Rejected, message: e.to_string(), ..Default::default() };
                    p.publish(&r).await;
                }
            }
        }
    }

    /// Gains changed through the parameters.
    async fn take_gains(&mut self) {
        for (name, [p, i, d]) in &self.gains {
            let Some(mut g) = self.manager.gains(name) else { continue };
            let (np, ni, nd) = (p.get(), i.get(), d.get());
            if (g.p, g.i, g.d) != (np, ni, nd) {
                (g.p, g.i, g.d) = (np, ni, nd);
                if let Err(e) = self.manager.set_gains(name, g) {
                    self.node.log(LogLevel::Warn, name, &format!("new gains not taken: {e}")).await;
                }
            }
        }
    }

    /// Efforts that reach nobody (the simulator not yet known through a router, or gone)
    /// must not wind the integrators up: the arm would be thrown once they do. Zenoh's
    /// matching status, asked each cycle: its matching listener was seen to miss a simulator
    /// in another process (the integrators then stayed at zero for good).
    async fn watch_listener(&mut self) {
        let heard = self.efforts.has_subscribers().await;
        if heard != self.delivering {
            self.delivering = heard;
            let (level, what) = if heard {
                (LogLevel::Info, "hardware/effort has a listener again: the controllers drive the joints")
            } else {
                (LogLevel::Warn, "nothing listens to hardware/effort (is the simulator running?): the PID integrators are held at zero")
            };
            self.node.log(level, "effort_listener", what).await;
        }
        if !self.delivering {
            self.manager.reset_pids();
        }
    }

    /// Positions first: the simulator (in lockstep) steps once the efforts are in.
    async fn publish(&self, state: &JointState, out: Output) {
        if let (Some(p), false) = (&self.out.positions, out.positions.is_empty()) {
            let (name, position) = out.positions.iter().map(|(j, v)| (state.name.get(*j).cloned().unwrap_or_default(), *v)).unzip();
            p.publish(&braco_msgs::JointPositions { stamp: state.stamp, step: 0, name, position }).await;
        }
        let msg = JointEfforts { stamp: state.stamp, step: 0, name: state.name.clone(), effort: out.efforts };
        if let Err(e) = self.efforts.put(&msg).await {
            tracing::warn!("hardware/effort: {e}");
        }
        if let Some(js) = out.joint_states {
            self.out.joint_states.publish(&js).await;
        }
        for r in out.step_responses {
            if let Some(p) = of(&self.out.step_responses, &r.controller) {
                p.publish(&r).await;
            }
        }
        for (name, r) in out.results {
            if let Some(p) = of(&self.out.results, &name) {
                p.publish(&r).await;
            }
        }
        for (name, s) in out.states {
            if let Some(p) = of(&self.out.states, &name) {
                p.publish(&s).await;
            }
        }
    }
}

/// The publisher of `controller` in `list`.
fn of<'a, T>(list: &'a [(String, Publisher<T>)], controller: &str) -> Option<&'a Publisher<T>> {
    list.iter().find(|(n, _)| n == controller).map(|(_, p)| p)
}

/// Reports a refused command or trajectory on `rosout`, naming the controller's command key.
async fn report_command(node: &Node, controller: &str, problem: &(dyn std::fmt::Display + Sync)) {
    match topics::controller_command(controller) {
        Ok(topic) => node.report_bad_input(&topic.key(node.namespace()), problem).await,
        Err(bad_name) => node.report_bad_input(controller, &format!("{problem} ({bad_name})")).await,
    }
}
