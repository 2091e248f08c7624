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

use braco_msgs::{topics, Float64, JointEfforts};
use braco_robot::Robot;
use braco_runtime::{in_range, Error, Node, Param, Queue};
use tokio::sync::mpsc;

use crate::{config::ControllerConfig, ControllerManager};

/// Starts the controller manager; it runs until the returned task is aborted.
pub async fn spawn(
    node: Node,
    robot: Arc<Robot>,
    config: ControllerConfig,
    gravity: [f64; 3],
) -> Result<tokio::task::JoinHandle<()>, Error> {
    let mut manager = ControllerManager::new(&robot, &config, gravity.into())
        .map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?;
    // The newest state only: a controller answers the arm as it is now. A queue of states
    // let a busy machine put the answers a second behind the arm (the PIDs then drive it
    // into oscillation); the simulator waits for the answers instead (`max_control_delay`).
    let mut states = node.subscriber(&topics::HARDWARE_STATE, Queue::KeepLast(1)).await?;
    let efforts = node.publisher(&topics::HARDWARE_EFFORT).await?;
    // Only when a position_controllers/* controller runs.
    let positions = match manager.uses_position_interface() {
        true => Some(node.publisher(&topics::HARDWARE_POSITION).await?),
        false => None,
    };
    let joint_states = node.publisher(&topics::JOINT_STATES).await?;
    let (tx, mut commands) = mpsc::channel::<(String, f64)>(1024);
    let mut tasks = Vec::new();
    let mut state_pubs = Vec::new();
    let mut step_pubs = Vec::new();
    let mut gains: Vec<(String, [Param<f64>; 3])> = Vec::new();
    for name in manager.commandable() {
        let mut sub = node.subscriber(&topics::controller_command(&name)?, Queue::Fifo(64)).await?;
        let tx = tx.clone();
        let n = name.clone();
        tasks.push(tokio::spawn(async move {
            while let Ok(Float64 { data }) = sub.recv().await {
                if tx.send((n.clone(), data)).await.is_err() {
                    return;
                }
            }
        }));
        state_pubs.push((name.clone(), node.publisher(&topics::controller_state(&name)?).await?));
        step_pubs.push((name.clone(), node.publisher(&topics::controller_step_response(&name)?).await?));
        let g = manager.gains(&name).unwrap_or_default();
        let p = |leaf: &str, v: f64, what: &str| node.declare_param(&format!("{name}/pid/{leaf}"), v, what, in_range(-1e9, 1e9));
        gains.push((name.clone(), [p("p", g.p, "proportional gain")?, p("i", g.i, "integral gain")?, p("d", g.d, "derivative gain")?]));
    }
    let (ttx, mut trajectories) = mpsc::channel::<(String, braco_msgs::JointTrajectory)>(64);
    let mut result_pubs = Vec::new();
    for name in manager.trajectory_controllers() {
        let mut sub = node.subscriber(&topics::trajectory_command(&name)?, Queue::Fifo(16)).await?;
        let tx = ttx.clone();
        let n = name.clone();
        tasks.push(tokio::spawn(async move {
            while let Ok(t) = sub.recv().await {
                if tx.send((n.clone(), t)).await.is_err() {
                    return;
                }
            }
        }));
        result_pubs.push((name.clone(), node.publisher(&topics::trajectory_result(&name)?).await?));
        state_pubs.push((name.clone(), node.publisher(&topics::controller_state(&name)?).await?));
    }
    // A gripper takes a Float64 command (above) and answers each with a result.
    for name in manager.grippers() {
        result_pubs.push((name.clone(), node.publisher(&topics::trajectory_result(&name)?).await?));
    }
    // The emergency stops, one outside the node's namespace: plain subscriptions to their
    // keys; the arm is stopped while either says so.
    let keys = topics::estop_keys(node.namespace());
    let (estop_tx, estop_rx) = tokio::sync::watch::channel(vec![false; keys.len()]);
    let estop_tx = Arc::new(estop_tx);
    for (i, key) in keys.into_iter().enumerate() {
        let mut estop_sub = node.subscriber_at::<braco_msgs::Bool>(key, Queue::Fifo(16)).await?;
        let tx = estop_tx.clone();
        tasks.push(tokio::spawn(async move {
            while let Ok(b) = estop_sub.recv().await {
                tx.send_modify(|v| v[i] = b.data);
            }
        }));
    }
    Ok(tokio::spawn(async move {
        let _tasks = tasks;
        // Whether the efforts have a listener; assumed at first, so that only a change is logged.
        let mut delivering = true;
        while let Ok(state) = states.recv().await {
            let stop = estop_rx.borrow().iter().any(|s| *s);
            if stop != manager.estop() {
                manager.set_estop(stop);
                let what = if stop {
                    "emergency stop: every joint holds where it is; commands are refused"
                } else {
                    "emergency stop released: commands are taken again"
                };
                node.log(if stop { braco_msgs::LogLevel::Warn } else { braco_msgs::LogLevel::Info }, "estop", what).await;
            }
            while let Ok((name, value)) = commands.try_recv() {
                if let Err(e) = manager.set_command(&name, value) {
                    report_command(&node, &name, &e).await;
                }
            }
            while let Ok((name, t)) = trajectories.try_recv() {
                if let Err(e) = manager.set_trajectory(&name, t) {
                    report_command(&node, &name, &e).await;
                    if let Some((_, p)) = result_pubs.iter().find(|(n, _)| *n == name) {
                        let r = braco_msgs::MotionResult {
                            stamp: state.stamp,
                            status: braco_msgs::MotionStatus::Rejected,
                            message: e.to_string(),
                            ..Default::default()
                        };
                        p.publish(&r).await;
                    }
                }
            }
            for (name, [p, i, d]) in &gains {
                if let Some(mut g) = manager.gains(name) {
                    let (np, ni, nd) = (p.get(), i.get(), d.get());
                    if (g.p, g.i, g.d) != (np, ni, nd) {
                        (g.p, g.i, g.d) = (np, ni, nd);
                        if let Err(e) = manager.set_gains(name, g) {
                            node.log(braco_msgs::LogLevel::Warn, name, &format!("new gains not taken: {e}")).await;
                        }
                    }
                }
            }
            // Efforts that reach nobody (the simulator not yet known through a router, or
            // gone) must not wind the integrators up: the arm would be thrown once they do.
            // Zenoh's matching status, asked each cycle: its matching listener was seen to miss
            // a simulator in another process (the integrators then stayed at zero for good).
            let heard = efforts.has_subscribers().await;
            if heard != delivering {
                delivering = heard;
                let what = if heard {
                    "hardware/effort has a listener again: the controllers drive the joints"
                } else {
                    "nothing listens to hardware/effort (is the simulator running?): the PID integrators are held at zero"
                };
                node.log(if heard { braco_msgs::LogLevel::Info } else { braco_msgs::LogLevel::Warn }, "effort_listener", what).await;
            }
            if !delivering {
                manager.reset_pids();
            }
            let out = match manager.update(&state) {
                Ok(out) => out,
                Err(e) => {
                    node.report_bad_input(states.key(), &e).await;
                    continue;
                }
            };
            // Positions first: the simulator (in lockstep) steps once the efforts are in.
            if let (Some(p), false) = (&positions, out.positions.is_empty()) {
                let (name, position) = out.positions.iter().map(|(j, v)| (state.name.get(*j).cloned().unwrap_or_default(), *v)).unzip();
                p.publish(&braco_msgs::JointPositions { stamp: state.stamp, step: 0, name, position }).await;
            }
            let msg = JointEfforts { stamp: state.stamp, step: 0, name: state.name.clone(), effort: out.efforts };
            if let Err(e) = efforts.put(&msg).await {
                tracing::warn!("hardware/effort: {e}");
            }
            if let Some(js) = out.joint_states {
                joint_states.publish(&js).await;
            }
            for r in out.step_responses {
                if let Some((_, p)) = step_pubs.iter().find(|(n, _)| *n == r.controller) {
                    p.publish(&r).await;
                }
            }
            for (name, r) in out.results {
                if let Some((_, p)) = result_pubs.iter().find(|(n, _)| *n == name) {
                    p.publish(&r).await;
                }
            }
            for (name, s) in out.states {
                if let Some((_, p)) = state_pubs.iter().find(|(n, _)| *n == name) {
                    p.publish(&s).await;
                }
            }
        }
    }))
}

/// Reports a refused command or trajectory on `rosout`, naming the controller's command key.
async fn report_command(node: &Node, controller: &str, problem: &(dyn std::fmt::Display + Sync)) {
    match topics::controller_command(controller) {
        Ok(topic) => node.report_bad_input(&topic.key(node.namespace()), problem).await,
        Err(bad_name) => node.report_bad_input(controller, &format!("{problem} ({bad_name})")).await,
    }
}
