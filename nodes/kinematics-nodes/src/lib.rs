//! The kinematics node: a thin wrapper that serves `braco-kinematics` over Zenoh.
//!
//! - service `P/fk/compute`: [`JointGoal`] → [`PoseStamped`] of the tip (pure FK, no motion);
//! - service `P/ik/solve`: [`PoseGoal`] → [`MotionResult`] with every solution, each checked
//!   by FK (geometric for yaw–pitch–pitch arms, numerical otherwise), nearest to the
//!   current joints first; nothing moves;
//! - topic `P/ee_pose`: the tip's pose, from FK of every `P/joint_states` message.
//!
//! With a [`World`] (a scene; the launch gives one, the floor at least):
//! - service `P/plan`: [`PlanGoal`] → [`PlanResult`], a path around the scene from the
//!   current joints (or the goal's `start`), timed; nothing moves;
//! - services `P/scene/add`, `P/scene/move`, `P/scene/remove`: [`SceneObject`] → the
//!   [`PlanningScene`] after the change;
//! - topic `P/scene`: the scene, on every change and once a second.
//!
//! Goals on `P/fk/goal` and `P/ik/goal`, which move the arm through its position
//! controllers and report on `P/fk/result` / `P/ik/result`, are `braco-motion`'s, which the
//! launch runs beside this node.

use std::sync::{Arc, Mutex};

use braco_kinematics::{Chain, JointOrderError, KinematicsError};
use braco_motion::{pose_msg, solve, World};
use braco_msgs::{
    services::{FK_COMPUTE, IK_SOLVE, PLAN, SCENE_ADD, SCENE_MOVE, SCENE_REMOVE},
    topics, JointGoal, JointState, PlanGoal, PlanningScene, PoseGoal, PoseStamped, SceneObject,
};
use braco_robot::Robot;
use braco_runtime::{Error, Node, Queue};

/// Why `fk/compute` refused a request (the caller's error reply).
#[derive(Debug, thiserror::Error)]
pub enum FkError {
    /// The goal's names are not the chain's joints.
    #[error(transparent)]
    Joints(#[from] JointOrderError),
    /// A value is out of its limits or not finite.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

/// Runs the kinematics node until the returned handles are dropped.
pub async fn spawn(node: Node, robot: Arc<Robot>, world: Option<Arc<World>>) -> Result<Vec<tokio::task::JoinHandle<()>>, Error> {
    let chain = Arc::new(Chain::new(&robot, None).map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?);
    let current = Arc::new(Mutex::new(chain.mid_limits()));
    let mut tasks = Vec::new();
    if let Some(world) = world {
        tasks.push(serve_world(&node, chain.clone(), current.clone(), world).await?);
    }

    let c = chain.clone();
    let fk = node
        .serve(&FK_COMPUTE, move |goal: JointGoal| {
            let c = c.clone();
            async move {
                let q = c.order(&goal.name, &goal.position).map_err(FkError::from)?;
                let tip = c.fk(&q).map_err(FkError::from)?;
                Ok::<_, FkError>(PoseStamped {
                    stamp: 0.0,
                    frame_id: c.root_name().into(),
                    child_frame_id: c.tip_name().into(),
                    pose: pose_msg(&tip),
                })
            }
        })
        .await?;

    let (c, cur) = (chain.clone(), current.clone());
    let ik_handle = node
        .serve(&IK_SOLVE, move |goal: PoseGoal| {
            let (c, cur) = (c.clone(), cur.clone());
            async move { Ok::<_, std::convert::Infallible>(solve(&c, &goal, &cur.lock().map(|q| q.clone()).unwrap_or_default())) }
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
    tasks.push(state_task);
    Ok(tasks)
}

/// The `plan` service, the scene's services, and the `scene` topic.
async fn serve_world(
    node: &Node,
    chain: Arc<Chain>,
    current: Arc<Mutex<Vec<f64>>>,
    world: Arc<World>,
) -> Result<tokio::task::JoinHandle<()>, Error> {
    let (w, c) = (world.clone(), chain.clone());
    let plan = node
        .serve(&PLAN, move |goal: PlanGoal| {
            let (w, c, cur) = (w.clone(), c.clone(), current.clone());
            async move {
                let now = cur.lock().map(|q| q.clone()).unwrap_or_default();
                // Planning is work for a thread, not for the runtime's.
                // A join error: the planner panicked (a bug), said to the caller in its words.
                tokio::task::spawn_blocking(move || w.plan(&c, &goal, &now).0).await
            }
        })
        .await?;
    let edit = |f: fn(&World, &SceneObject) -> Result<PlanningScene, braco_motion::SceneChangeError>| {
        let w = world.clone();
        move |o: SceneObject| {
            let w = w.clone();
            async move { f(&w, &o) }
        }
    };
    let add = node.serve(&SCENE_ADD, edit(World::add)).await?;
    let moved = node.serve(&SCENE_MOVE, edit(World::move_object)).await?;
    let remove = node.serve(&SCENE_REMOVE, edit(World::remove)).await?;
    let scene = node.publisher(&topics::SCENE).await?;
    Ok(tokio::spawn(async move {
        let _keep = (plan, add, moved, remove);
        // On every change (looked for ten times a second) and once a second.
        let mut seen = u64::MAX;
        let mut tick = tokio::time::interval(std::time::Duration::from_millis(100));
        let mut ticks = 0u32;
        loop {
            tick.tick().await;
            ticks += 1;
            let version = world.version();
            if version != seen || ticks.is_multiple_of(10) {
                seen = version;
                scene.publish(&world.scene_msg(0.0)).await;
            }
        }
    }))
}
