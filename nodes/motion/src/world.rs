//! The scene an arm's goals avoid, shared by the kinematics node (which serves `plan` and the
//! scene's services) and the motion goals (which plan around it): `braco-planning` behind a
//! lock, with the messages it is read and changed by.

use std::{
    path::PathBuf,
    sync::{Arc, RwLock},
    time::{Duration, Instant},
};

use braco_kinematics::{ik::Target, Chain};
use braco_msgs::{
    JointTrajectory, JointTrajectoryPoint, MotionStatus, PlanGoal, PlanResult, PlanningScene, Point, Pose, Quaternion, SceneObject,
};
use braco_planning::{
    goals,
    scene::{Object, Shape},
    timing::{self, JointLimits, TimedPoint},
    Checker, CollisionModel, PlanOptions, Planner, Scene,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// The arm's collision model, the scene, and the checker of the two.
#[derive(Debug)]
pub struct World {
    model: Arc<CollisionModel>,
    limits: JointLimits,
    state: RwLock<State>,
}

#[derive(Debug)]
struct State {
    scene: Scene,
    checker: Arc<Checker>,
    /// Bumped at every change.
    version: u64,
}

/// What is wrong with a change to the scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneChangeError {
    /// The object does not say what it is.
    #[error("object `{name}`: {problem}")]
    Object {
        /// Its name.
        name: String,
        /// What is wrong, and what to write.
        problem: String,
    },
    /// A size that is not a positive number of metres.
    #[error("object `{name}`: {source}")]
    Size {
        /// Its name.
        name: String,
        /// Which size.
        #[source]
        source: braco_planning::scene::SizeError,
    },
    /// No such object, or two of one name.
    #[error(transparent)]
    Scene(#[from] braco_planning::SceneError),
}

/// Why a motion cannot go to its goal.
#[derive(Debug, thiserror::Error)]
pub enum RouteError {
    /// The arm would collide at the goal.
    #[error("the goal is in collision: {0}")]
    GoalInCollision(braco_planning::Contact),
    /// The straight motion is blocked and the planner found no way around.
    #[error("the straight motion to the goal collides, and planning around failed: {planner}")]
    Blocked {
        /// The planner's reason (a start in collision, no path within the budget).
        planner: String,
    },
}

impl World {
    /// The world of `model` in `scene`.
    pub fn new(model: Arc<CollisionModel>, scene: Scene) -> Arc<World> {
        let limits = JointLimits::from_model(&model);
        let checker = Arc::new(Checker::new(model.clone(), &scene));
        Arc::new(World { model, limits, state: RwLock::new(State { scene, checker, version: 0 }) })
    }

    /// The model.
    pub fn model(&self) -> &Arc<CollisionModel> {
        &self.model
    }

    /// The checker of the scene as it is now (a change makes a new one).
    pub fn checker(&self) -> Arc<Checker> {
        self.state.read().unwrap_or_else(|e| e.into_inner()).checker.clone()
    }

    /// How many changes the scene has had.
    pub fn version(&self) -> u64 {
        self.state.read().unwrap_or_else(|e| e.into_inner()).version
    }

    /// The scene as a message.
    pub fn scene_msg(&self, stamp: f64) -> PlanningScene {
        let state = self.state.read().unwrap_or_else(|e| e.into_inner());
        let frame_id = self.model.robot_model().links[self.model.robot_model().root].name.clone();
        PlanningScene { stamp, frame_id, objects: state.scene.objects.iter().map(object_msg).collect() }
    }

    fn change(&self, f: impl FnOnce(&mut Scene) -> Result<(), SceneChangeError>) -> Result<PlanningScene, SceneChangeError> {
        {
            let mut state = self.state.write().unwrap_or_else(|e| e.into_inner());
            let mut scene = state.scene.clone();
            f(&mut scene)?;
            state.checker = Arc::new(Checker::new(self.model.clone(), &scene));
            state.scene = scene;
            state.version += 1;
        }
        Ok(self.scene_msg(0.0))
    }

    /// Adds an object (or replaces the one of its name).
    pub fn add(&self, msg: &SceneObject) -> Result<PlanningScene, SceneChangeError> {
        let object = object_from_msg(msg)?;
        self.change(|scene| {
            scene.insert(object);
            Ok(())
        })
    }

    /// Moves an object to `msg.pose`.
    pub fn move_object(&self, msg: &SceneObject) -> Result<PlanningScene, SceneChangeError> {
        let pose = isometry(&msg.pose);
        self.change(|scene| Ok(scene.move_to(&msg.name, pose)?))
    }

    /// Removes an object.
    pub fn remove(&self, msg: &SceneObject) -> Result<PlanningScene, SceneChangeError> {
        self.change(|scene| scene.remove(&msg.name).map(|_| ()).map_err(Into::into))
    }

    /// Whether the arm is free at `q` (chain order).
    pub fn is_free(&self, q: &[f64]) -> bool {
        let checker = self.checker();
        let mut scratch = checker.scratch();
        checker.is_free(q, &mut scratch)
    }

    /// Whether the straight joint-space motion from `a` to `b` is free.
    pub fn motion_is_free(&self, a: &[f64], b: &[f64]) -> bool {
        let checker = self.checker();
        let mut scratch = checker.scratch();
        checker.motion_is_free(a, b, PlanOptions::default().tolerance, &mut scratch, &mut 0)
    }

    /// The contact of the arm at `q` (chain order), if it is in one.
    pub fn contact(&self, q: &[f64]) -> Option<braco_planning::Contact> {
        let checker = self.checker();
        let mut scratch = checker.scratch();
        checker.contact(q, &mut scratch)
    }

    /// A plan for `goal` from `current` (chain order), timed; `rejected` with the reason when
    /// there is none. Nothing moves.
    pub fn plan(&self, chain: &Chain, goal: &PlanGoal, current: &[f64]) -> (PlanResult, Vec<TimedPoint>) {
        let began = Instant::now();
        let mut r = PlanResult { id: goal.id.clone(), name: chain.joint_names(), ..Default::default() };
        let reject = |mut r: PlanResult, message: String| {
            r.status = MotionStatus::Rejected;
            r.message = message;
            (r, Vec::new())
        };
        let start = if goal.start.is_empty() { current.to_vec() } else { goal.start.clone() };
        let checker = self.checker();
        let target = match (goal.position.is_empty(), goal.target) {
            (false, None) => match chain.order(&goal.name, &goal.position) {
                Ok(q) => q,
                Err(e) => return reject(r, e.to_string()),
            },
            (true, Some(p)) => {
                if !p.iter().all(|v| v.is_finite()) {
                    return reject(r, format!("the target {p:?} is not finite"));
                }
                let orientation = match goal.orientation {
                    Some([x, y, z, w]) => match nalgebra::Unit::try_new(nalgebra::Quaternion::new(w, x, y, z), 1e-9) {
                        Some(q) => Some(q),
                        None => return reject(r, format!("the orientation [{x}, {y}, {z}, {w}] is not a rotation")),
                    },
                    None => None,
                };
                if start.len() != chain.dof() {
                    return reject(
                        r,
                        format!("the start has {} values; the chain has {}: {}", start.len(), chain.dof(), chain.joint_names().join(", ")),
                    );
                }
                let t = Target { position: nalgebra::Vector3::from(p), orientation };
                match goals::free_goals(&checker, &t, &start) {
                    Ok(free) => free[0].q.to_vec(),
                    Err(e) => return reject(r, e.to_string()),
                }
            }
            (false, Some(_)) => return reject(r, "give the goal as joint `position` or as a `target`, not both".into()),
            (true, None) => return reject(r, "give the goal as joint `position` or as a tip `target` [x, y, z]".into()),
        };
        let defaults = PlanOptions::default();
        let options = PlanOptions {
            seed: goal.seed,
            max_iterations: goal.max_iterations.map_or(defaults.max_iterations, |n| n as usize),
            time_limit: goal.time_limit.filter(|t| t.is_finite() && *t > 0.0).map(Duration::from_secs_f64),
            ..defaults
        };
        match Planner::new(&checker, options).plan(&start, &target) {
            Ok(plan) => {
                let timed = timing::time_path(&plan.path, &self.limits);
                r.trajectory = trajectory(chain, &timed);
                r.message = format!(
                    "{} waypoints ({} before shortcutting) in {} iterations; {:.2} s at the joints' limits",
                    plan.path.len(),
                    plan.found_waypoints,
                    plan.iterations,
                    timed.last().map_or(0.0, |p| p.time_from_start)
                );
                r.path = plan.path;
                r.iterations = plan.iterations as u64;
                r.planning_time = began.elapsed().as_secs_f64();
                (r, timed)
            }
            Err(e) => {
                r.planning_time = began.elapsed().as_secs_f64();
                reject(r, e.to_string())
            }
        }
    }
}

impl World {
    /// How to move from `current` to `goal` (chain order): none when the straight joint-space
    /// motion is free (move straight); a timed path around the scene when it is blocked.
    ///
    /// An arm that starts in contact (at rest on the floor, as an arm at zero lies) first leaves
    /// it along the straight line to the goal, to the first free configuration on it, and plans
    /// from there; when nothing on that line is free it moves straight, as without a scene.
    pub fn route(&self, chain: &Chain, current: &[f64], goal: &[f64]) -> Result<Option<Vec<TimedPoint>>, RouteError> {
        if let Some(c) = self.contact(goal) {
            return Err(RouteError::GoalInCollision(c));
        }
        let mut from = current.to_vec();
        let mut leave = None;
        if self.contact(current).is_some() {
            const STEPS: usize = 100;
            let lerp = |t: f64| -> Vec<f64> { current.iter().zip(goal).map(|(a, b)| a + (b - a) * t).collect() };
            match (1..=STEPS).map(|i| lerp(i as f64 / STEPS as f64)).find(|q| self.is_free(q)) {
                Some(q) => {
                    leave = Some(current.to_vec());
                    from = q;
                }
                None => return Ok(None),
            }
        }
        if leave.is_none() && self.motion_is_free(&from, goal) {
            return Ok(None);
        }
        let (r, _) = self.plan(chain, &PlanGoal { position: goal.to_vec(), start: from, ..Default::default() }, current);
        if r.status == MotionStatus::Rejected {
            return Err(RouteError::Blocked { planner: r.message });
        }
        let path: Vec<Vec<f64>> = leave.into_iter().chain(r.path).collect();
        Ok(Some(timing::time_path(&path, &self.limits)))
    }
}

/// The timed points as a `JointTrajectory`.
fn trajectory(chain: &Chain, timed: &[TimedPoint]) -> JointTrajectory {
    JointTrajectory {
        stamp: 0.0,
        joint_names: chain.joint_names(),
        points: timed
            .iter()
            .map(|p| JointTrajectoryPoint {
                positions: p.positions.clone(),
                velocities: p.velocities.clone(),
                time_from_start: p.time_from_start,
                ..Default::default()
            })
            .collect(),
    }
}

fn isometry(p: &Pose) -> Isometry3<f64> {
    let q = nalgebra::Quaternion::new(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
    let rotation = if q.norm() > 1e-9 { UnitQuaternion::from_quaternion(q) } else { UnitQuaternion::identity() };
    Isometry3::from_parts(Translation3::new(p.position.x, p.position.y, p.position.z), rotation)
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    let (t, q) = (iso.translation.vector, iso.rotation.coords);
    Pose { position: Point { x: t.x, y: t.y, z: t.z }, orientation: Quaternion { x: q.x, y: q.y, z: q.z, w: q.w } }
}

fn object_msg(o: &Object) -> SceneObject {
    let (size, mesh) = match &o.shape {
        Shape::Box { size } => (size.to_vec(), String::new()),
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => (vec![*radius, *length], String::new()),
        Shape::Sphere { radius } => (vec![*radius], String::new()),
        Shape::Mesh { file, .. } => (vec![1.0; 3], file.as_ref().map(|f| f.display().to_string()).unwrap_or_default()),
        Shape::HalfSpace => (vec![], String::new()),
    };
    SceneObject { name: o.name.clone(), shape: o.shape.kind().into(), size, pose: pose(&o.pose), mesh }
}

/// An obstacle from its message.
pub fn object_from_msg(msg: &SceneObject) -> Result<Object, SceneChangeError> {
    let wrong = |problem: String| SceneChangeError::Object { name: msg.name.clone(), problem };
    if msg.name.is_empty() {
        return Err(wrong("it has no `name`".into()));
    }
    let need = |n: usize, what: &str| {
        if msg.size.len() == n {
            Ok(())
        } else {
            Err(wrong(format!("a {} needs `size` {what}; it has {} numbers", msg.shape, msg.size.len())))
        }
    };
    let s = &msg.size;
    let shape = match msg.shape.as_str() {
        "box" => need(3, "[x, y, z] (full sides, m)").map(|_| Shape::Box { size: [s[0], s[1], s[2]] })?,
        "cylinder" => need(2, "[radius, length] (m)").map(|_| Shape::Cylinder { radius: s[0], length: s[1] })?,
        "capsule" => need(2, "[radius, length] (m)").map(|_| Shape::Capsule { radius: s[0], length: s[1] })?,
        "sphere" => need(1, "[radius] (m)").map(|_| Shape::Sphere { radius: s[0] })?,
        "mesh" => {
            let scale = if s.is_empty() { [1.0; 3] } else { need(3, "[sx, sy, sz] (the mesh's scale)").map(|_| [s[0], s[1], s[2]])? };
            let path = PathBuf::from(&msg.mesh);
            let file = braco_robot::TriMesh::read(&path, scale).map_err(|e| wrong(format!("its mesh `{}`: {e}", msg.mesh)))?;
            Shape::Mesh { file: Some(path), mesh: Arc::new(file.mesh) }
        }
        other => return Err(wrong(format!("unknown shape `{other}`; one of box, cylinder, sphere, capsule, mesh"))),
    };
    braco_planning::scene::check_sizes(&shape).map_err(|source| SceneChangeError::Size { name: msg.name.clone(), source })?;
    Ok(Object { name: msg.name.clone(), shape, pose: isometry(&msg.pose) })
}
