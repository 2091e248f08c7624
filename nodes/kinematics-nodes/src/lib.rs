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
    services::{COLLISION_CHECK, FK_COMPUTE, IK_SOLVE, PLAN, SCENE_ADD, SCENE_MOVE, SCENE_REMOVE},
    topics, JointGoal, JointState, PlanGoal, PlanningScene, PoseGoal, PoseStamped, SceneObject,
};
use braco_robot::Robot;
use braco_runtime::{Error, Node, Publisher, Queue, ServiceHandle, Subscriber};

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
    let kinematics = KinematicsNode::new(node, robot, world).await?;
    Ok(vec![tokio::spawn(kinematics.run())])
}

/// The kinematics node: [`KinematicsNode::new`] declares its services and topics,
/// [`KinematicsNode::turn`] answers one `joint_states` message with the tip's pose,
/// [`KinematicsNode::run`] turns until `joint_states` ends, publishing the scene beside.
pub struct KinematicsNode {
    node: Node,
    chain: Arc<Chain>,
    /// The latest joints (chain order), the start of an IK search or a plan.
    current: Arc<Mutex<Vec<f64>>>,
    states: Subscriber<JointState>,
    ee: Publisher<PoseStamped>,
    /// The scene and its `scene` publisher, when the node has a world.
    world: Option<(Arc<World>, Publisher<PlanningScene>)>,
    _services: Vec<ServiceHandle>,
}

impl std::fmt::Debug for KinematicsNode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KinematicsNode").field("node", &self.node.name()).finish_non_exhaustive()
    }
}

impl KinematicsNode {
    /// The services of `robot`'s chain (and of `world`, when given), declared on `node`.
    pub async fn new(node: Node, robot: Arc<Robot>, world: Option<Arc<World>>) -> Result<Self, Error> {
        let chain = Arc::new(Chain::new(&robot, None).map_err(|e| Error::Setup { node: node.name().into(), reason: e.to_string() })?);
        let current = Arc::new(Mutex::new(chain.mid_limits()));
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
        let ik = node
            .serve(&IK_SOLVE, move |goal: PoseGoal| {
                let (c, cur) = (c.clone(), cur.clone());
                async move { Ok::<_, std::convert::Infallible>(solve(&c, &goal, &cur.lock().map(|q| q.clone()).unwrap_or_default())) }
            })
            .await?;
        let mut services = vec![fk, ik];
        let world = match world {
            Some(world) => {
                services.extend(serve_world(&node, chain.clone(), current.clone(), world.clone()).await?);
                Some((world, node.publisher(&topics::SCENE).await?))
            }
            None => None,
        };
        let states = node.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await?;
        let ee = node.publisher(&topics::EE_POSE).await?;
        Ok(KinematicsNode { node, chain, current, states, ee, world, _services: services })
    }

    /// Answers `joint_states` until it ends; publishes the scene on every change (looked for
    /// ten times a second) and once a second.
    pub async fn run(mut self) {
        let mut seen = u64::MAX;
        let mut tick = tokio::time::interval(std::time::Duration::from_millis(100));
        let mut ticks = 0u32;
        loop {
            tokio::select! {
                js = self.states.recv() => match js {
                    Ok(js) => self.turn(js).await,
                    Err(_) => return,
                },
                _ = tick.tick(), if self.world.is_some() => {
                    ticks += 1;
                    if let Some((world, scene)) = &self.world {
                        let version = world.version();
                        if version != seen || ticks.is_multiple_of(10) {
                            seen = version;
                            scene.publish(&world.scene_msg(0.0)).await;
                        }
                    }
                }
            }
        }
    }

    /// The tip's pose for `js` on `ee_pose`, and `js` kept as the current joints; a state
    /// that does not fit the chain is reported.
    pub async fn turn(&mut self, js: JointState) {
        let JointState { stamp, name, position, .. } = js;
        let c = &self.chain;
        match c.state_of(&name, &position).map_err(|e| e.to_string()).and_then(|q| c.fk(&q).map(|t| (q, t)).map_err(|e| e.to_string())) {
            Ok((q, tip)) => {
                if let Ok(mut cur) = self.current.lock() {
                    *cur = q;
                }
                let msg = PoseStamped { stamp, frame_id: c.root_name().into(), child_frame_id: c.tip_name().into(), pose: pose_msg(&tip) };
                if let Err(e) = self.ee.put(&msg).await {
                    tracing::warn!("ee_pose: {e}");
                }
            }
            Err(e) => self.node.report_bad_input(self.states.key(), &e).await,
        }
    }
}

/// A `P/collision/check` request with a configuration that is not one of the chain's.
#[derive(Debug, thiserror::Error)]
#[error("configuration {k} is not {dof} finite joint values, chain order")]
struct NotAConfiguration {
    k: usize,
    dof: usize,
}

/// The answer of `P/collision/check`: each configuration (or each motion) against the scene,
/// with the sphere model and resolution braco's own planner uses.
fn collision_report(world: &World, c: &braco_msgs::CollisionCheck) -> braco_msgs::CollisionReport {
    let mut contact = String::new();
    let free = if c.motion {
        c.configurations
            .windows(2)
            .map(|w| {
                let ok = world.motion_is_free(&w[0], &w[1]);
                if !ok && contact.is_empty() {
                    contact = format!("the motion from {:?} to {:?} is not free", w[0], w[1]);
                }
                ok
            })
            .collect()
    } else {
        c.configurations
            .iter()
            .map(|q| match world.contact(q) {
                Some(found) => {
                    if contact.is_empty() {
                        contact = found.to_string();
                    }
                    false
                }
                None => true,
            })
            .collect()
    };
    braco_msgs::CollisionReport { free, contact }
}

/// The `plan` service, the collision check and the scene's services.
async fn serve_world(
    node: &Node,
    chain: Arc<Chain>,
    current: Arc<Mutex<Vec<f64>>>,
    world: Arc<World>,
) -> Result<Vec<ServiceHandle>, Error> {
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
    let (w, dof) = (world.clone(), chain.dof());
    let check = node
        .serve(&COLLISION_CHECK, move |c: braco_msgs::CollisionCheck| {
            let w = w.clone();
            async move {
                match c.configurations.iter().position(|q| q.len() != dof || !q.iter().all(|v| v.is_finite())) {
                    Some(k) => Err(NotAConfiguration { k, dof }),
                    None => Ok(tokio::task::spawn_blocking(move || collision_report(&w, &c)).await.unwrap_or_default()),
                }
            }
        })
        .await?;
    Ok(vec![
        plan,
        check,
        node.serve(&SCENE_ADD, edit(World::add)).await?,
        node.serve(&SCENE_MOVE, edit(World::move_object)).await?,
        node.serve(&SCENE_REMOVE, edit(World::remove)).await?,
    ])
}
