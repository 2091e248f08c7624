//! The kinematics node: a thin wrapper that serves `braco-kinematics` over Zenoh.
//!
//! - service `P/fk/compute`: [`JointGoal`] → [`PoseStamped`] of the tip (pure FK, no motion);
//! - service `P/ik/solve`: [`PoseGoal`] → [`MotionResult`] with every solution, each checked
//!   by FK (geometric for yaw–pitch–pitch arms, numerical otherwise), nearest to the
//!   current joints first; nothing moves;
//! - topic `P/ee_pose`: the tip's pose, from FK of every `P/joint_states` message.
//!
//! Goals on `P/fk/goal` and `P/ik/goal`, which move the arm through its position
//! controllers and report on `P/fk/result` / `P/ik/result`, are `braco-motion`'s, which the
//! launch runs beside this node.

use std::sync::{Arc, Mutex};

use braco_kinematics::Chain;
use braco_motion::{pose_msg, solve};
use braco_msgs::{
    services::{FK_COMPUTE, IK_SOLVE},
    topics, JointGoal, JointState, PoseGoal, PoseStamped,
};
use braco_robot::Robot;
use braco_runtime::{Error, Node, Queue};

/// Runs the kinematics node until the returned handles are dropped.
pub async fn spawn(node: Node, robot: Arc<Robot>) -> Result<Vec<tokio::task::JoinHandle<()>>, Error> {
    let chain = Arc::new(Chain::new(&robot, None).map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?);
    let current = Arc::new(Mutex::new(chain.mid_limits()));

    let c = chain.clone();
    let fk = node
        .serve(&FK_COMPUTE, move |goal: JointGoal| {
            let c = c.clone();
            async move {
                let q = c.order(&goal.name, &goal.position).map_err(|e| e.to_string())?;
                let tip = c.fk(&q).map_err(|e| e.to_string())?;
                Ok(PoseStamped { stamp: 0.0, frame_id: c.root_name().into(), child_frame_id: c.tip_name().into(), pose: pose_msg(&tip) })
            }
        })
        .await?;

    let (c, cur) = (chain.clone(), current.clone());
    let ik_handle = node
        .serve(&IK_SOLVE, move |goal: PoseGoal| {
            let (c, cur) = (c.clone(), cur.clone());
            async move { Ok(solve(&c, &goal, &cur.lock().map(|q| q.clone()).unwrap_or_default())) }
        })
        .await?;

    let mut states = node.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await?;
    let ee = node.publisher(&topics::EE_POSE).await?;
    let (c, n) = (chain.clone(), node.clone());
    let state_task = tokio::spawn(async move {
        let _keep = (fk, ik_handle);
        while let Ok(js) = states.recv().await {
            let JointState { stamp, name, position, .. } = js;
            match c.state_of(&name, &position).map_err(|e| e.to_string()).and_then(|q| c.fk(&q).map(|t| (q, t)).map_err(|e| e.to_string()))
            {
                Ok((q, tip)) => {
                    if let Ok(mut cur) = current.lock() {
                        *cur = q;
                    }
                    let msg =
                        PoseStamped { stamp, frame_id: c.root_name().into(), child_frame_id: c.tip_name().into(), pose: pose_msg(&tip) };
                    if let Err(e) = ee.put(&msg).await {
                        tracing::warn!("ee_pose: {e}");
                    }
                }
                Err(e) => n.report_bad_input(states.key(), &e).await,
            }
        }
    });
    Ok(vec![state_task])
}
