//! Motion planning for braco arms: a path around obstacles, checked, then timed. Pure Rust,
//! `f64`, SI units, no Zenoh (the kinematics node and `braco plan` wrap it).
//!
//! The flow, in the order a plan is made:
//! - [`Scene`]: the obstacles (box, cylinder, sphere, capsule, mesh; each named, with a
//!   pose) and the floor, from braco's scene YAML or MoveIt's `PlanningScene` YAML.
//! - [`CollisionModel`]: the arm's links as spheres ([`spheres`]: built from the
//!   description's own collision geometry, covering it exactly), moved by the planned joints,
//!   with the pairs of links that are checked against each other (an SRDF's
//!   `disable_collisions` as it is, or adjacent links and the pairs found never to touch by
//!   sampling, as MoveIt's Setup Assistant does).
//! - [`Checker`]: is the arm free at a configuration, and along a straight motion (checked
//!   everywhere along it, not at samples, to a stated tolerance: 0.1 mm by default).
//! - [`Planner`]: RRT-Connect in joint space, then shortcutting. The same seed gives the
//!   same path; the budget is iterations, and a time limit only ends a request.
//! - [`goals`]: a pose goal as every IK branch that is free, nearest first.
//! - [`timing`]: the path timed within the joints' velocity and acceleration limits.
//! - [`ExactChecker`]: the real geometry (meshes and primitives, with parry), what a path is
//!   verified with.
//!
//! ```
//! use std::sync::Arc;
//! use braco_planning::{Checker, CollisionModel, ModelOptions, Planner, PlanOptions, Scene};
//! let robot = braco_robot::Robot::builtin("ur5").unwrap();
//! let model = Arc::new(CollisionModel::new(&robot, &ModelOptions::default()).unwrap());
//! let scene = Scene::from_yaml(
//!     "objects:\n  - {name: post, cylinder: {radius: 0.05, length: 1.0}, xyz: [0.45, 0.0, 0.5]}\n",
//!     "scene.yaml".as_ref(),
//! )
//! .unwrap();
//! let checker = Checker::new(model, &scene);
//! let start = [0.6, -1.2, 1.2, -1.57, -1.57, 0.0];
//! let goal = [-0.6, -1.2, 1.2, -1.57, -1.57, 0.0];
//! let plan = Planner::new(&checker, PlanOptions::default()).plan(&start, &goal).unwrap();
//! assert_eq!(plan.path.first().unwrap(), &start);
//! assert_eq!(plan.path.last().unwrap(), &goal);
//! ```

pub mod cache;
mod check;
mod contact;
mod exact;
mod geometry;
pub mod goals;
mod lanes;
mod model;
mod plan;
pub mod scene;
pub mod spheres;
pub mod timing;

pub use check::{Checker, Contact};
pub use exact::ExactChecker;
pub use model::{Body, CollisionModel, ModelError, ModelOptions, PairReason, Scratch, Srdf};
pub use plan::{distance, path_length, Plan, PlanError, PlanOptions, Planner};
pub use scene::{Object, Scene, SceneError, Shape};
