//! The planning assignment (after braco plans around obstacles itself): the student's
//! planner (an RRT, or any other) answers `P/planner/plan` (a `PlanGoal` → a `PlanResult`
//! whose `path` runs from the start to the goal), asking braco's kinematics node
//! `P/collision/check` whether configurations and motions are free, as braco's own planner
//! checks them.
//!
//! - [`cases`]: seeded: `free` (nothing between the start and the goal) and `around_box` (a
//!   box on the straight motion's way, which braco's own planner goes around);
//! - [`judge_path`]: the path from the start to the goal, free on the exact geometry (braco's
//!   [`ExactChecker`], the meshes and primitives, every [`RESOLUTION`] rad),
//!   with the length and planning time beside braco's own plan of the same problem.

use std::sync::Arc;

use braco_kinematics::Chain;
use braco_msgs::{MotionStatus, PlanResult};
use braco_planning::{path_length, Checker, CollisionModel, ExactChecker, PlanOptions, Planner, Scene};
use rand::{rngs::StdRng, SeedableRng};

use crate::{
    cases::{self, Case, Category, Goal, Obstacle},
    judge::{Finding, Problem},
};

/// m: the side of a case's box.
pub const BOX: f64 = 0.3;
/// The obstacle's name in the scene.
pub const OBSTACLE: &str = "obstacle";
/// rad: how finely a student's path is checked on the exact geometry, in joint space. On
/// arm_model (1.8 m from the shoulder to the tip) the arm's farthest point moves at most
/// 2 mm between two checks, against a box 300 mm across. (braco's own paths are verified
/// at a tenth of its planner's 0.1 mrad in its own tests; over a grading run of meshes that
/// would take minutes.)
pub const RESOLUTION: f64 = 1e-3;
/// rad or m: how near the path's ends must be to the start and the goal.
pub const AT_END: f64 = 1e-3;

/// The scene of a case: the floor, and its box if it has one (as the kinematics node's).
pub fn scene(obstacle: Option<&Obstacle>) -> Scene {
    let mut s = Scene::default();
    if let Some(o) = obstacle {
        s.insert(braco_planning::Object {
            name: OBSTACLE.into(),
            shape: braco_planning::Shape::Box { size: [o.size; 3] },
            pose: nalgebra::Isometry3::translation(o.center[0], o.center[1], o.center[2]),
        });
    }
    s
}

/// `n` cases with `seed`, half `free`, half `around_box`, each solved by braco's own planner
/// (`model`: the arm's collision model).
pub fn cases(chain: &Chain, model: &Arc<CollisionModel>, n: usize, seed: u64) -> Vec<Case> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out: Vec<Case> = Vec::with_capacity(n);
    let mut tries = 0;
    while out.len() < n && tries < 200 * n.max(1) {
        tries += 1;
        let category = if out.len().is_multiple_of(2) { Category::Free } else { Category::AroundBox };
        let (start, goal) = (cases::random_q(chain, &mut rng), cases::random_q(chain, &mut rng));
        let mid: Vec<f64> = start.iter().zip(&goal).map(|(a, b)| (a + b) / 2.0).collect();
        let tip = chain.fk_unchecked(&mid).translation.vector;
        let obstacle = (category == Category::AroundBox).then(|| Obstacle { center: [tip.x, tip.y, tip.z], size: BOX });
        let checker = Checker::new(model.clone(), &scene(obstacle.as_ref()));
        let mut scratch = checker.scratch();
        if !checker.is_free(&start, &mut scratch) || !checker.is_free(&goal, &mut scratch) {
            continue;
        }
        let straight = checker.motion_is_free(&start, &goal, PlanOptions::default().tolerance, &mut scratch, &mut 0);
        // A free case's straight motion is free; a box's blocks it, and braco goes around.
        if straight != (category == Category::Free) {
            continue;
        }
        if category == Category::AroundBox && Planner::new(&checker, PlanOptions::default()).plan(&start, &goal).is_err() {
            continue;
        }
        let k = out.iter().filter(|c| c.category == category).count();
        let description = match &obstacle {
            Some(o) => format!(
                "around a {:.1} m box at ({:.2}, {:.2}, {:.2}) m, on the straight motion's way",
                o.size, o.center[0], o.center[1], o.center[2]
            ),
            None => "nothing in the way".to_string(),
        };
        out.push(Case {
            id: format!("{}-{}", category.as_str(), k + 1),
            category,
            description,
            goal: Goal::Plan { start, goal, obstacle },
        });
    }
    out
}

fn finding(problem: Problem, text: impl Into<String>) -> Finding {
    Finding { problem, text: text.into() }
}

fn fmt_v(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "))
}

/// braco's own plan of a case: (its length, rad; its planning time, s), or why none.
pub fn braco_plan(model: &Arc<CollisionModel>, start: &[f64], goal: &[f64], obstacle: Option<&Obstacle>) -> Option<(f64, f64)> {
    let checker = Checker::new(model.clone(), &scene(obstacle));
    let began = std::time::Instant::now();
    let plan = Planner::new(&checker, PlanOptions::default()).plan(start, goal).ok()?;
    Some((path_length(&plan.path), began.elapsed().as_secs_f64()))
}

/// Judges a student's plan of a case. Empty: right.
pub fn judge_path(chain: &Chain, model: &Arc<CollisionModel>, case: &Case, result: &PlanResult) -> Vec<Finding> {
    let Goal::Plan { start, goal, obstacle } = &case.goal else { return Vec::new() };
    let message = result.message.trim();
    match result.status {
        MotionStatus::Succeeded => {}
        MotionStatus::Rejected if message.to_lowercase().contains("not implemented") => {
            return vec![finding(Problem::NotImplemented, message.to_string())]
        }
        _ => return vec![finding(Problem::RefusedReachable, format!("no path, where braco's planner finds one: \"{message}\""))],
    }
    let path = &result.path;
    let dof = chain.dof();
    if path.len() < 2 || path.iter().any(|q| q.len() != dof || !q.iter().all(|v| v.is_finite())) {
        return vec![finding(
            Problem::NotAPath,
            format!("{} waypoint(s): a path is at least the start and the goal, each {dof} finite joint values", path.len()),
        )];
    }
    let far = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let mut out = Vec::new();
    if far(&path[0], start) > AT_END {
        out.push(finding(Problem::NotFromStart, format!("the path starts at {}, not at the start {}", fmt_v(&path[0]), fmt_v(start))));
    }
    if far(&path[path.len() - 1], goal) > AT_END {
        out.push(finding(
            Problem::MissesGoal,
            format!("the path ends at {}, not at the goal {}", fmt_v(&path[path.len() - 1]), fmt_v(goal)),
        ));
    }
    let resolution = RESOLUTION;
    if let Some((q, contact)) = path_contact(model, &scene(obstacle.as_ref()), path) {
        out.push(finding(
            Problem::Collides,
            format!(
                "at {} the arm collides ({contact}), checked on the exact geometry every {resolution} rad: check every motion between two waypoints, not only the waypoints",
                fmt_v(&q)
            ),
        ));
    }
    out
}

/// The first contact along `path` on the exact geometry, checked every [`RESOLUTION`] rad,
/// with the configuration where it is. A motion that the planner's own checker certifies free
/// is free on the exact geometry too, and is not sampled: its spheres hold every point of each
/// link's geometry, a contact of spheres is confirmed on the convex hulls (which hold the
/// meshes), and it is certified everywhere along the motion to [`PlanOptions::tolerance`]
/// (0.1 mm), not only at samples. Only a motion it cannot certify is sampled on the meshes and
/// primitives, where the contact is found and named: on a grading run's paths that is most of
/// the exact check's time saved (docs/benchmarks.md, "Grading one student").
fn path_contact(model: &Arc<CollisionModel>, scene: &Scene, path: &[Vec<f64>]) -> Option<(Vec<f64>, braco_planning::Contact)> {
    let checker = Checker::new(model.clone(), scene);
    let exact = ExactChecker::new(model.clone(), scene);
    let (mut scratch, tolerance) = (checker.scratch(), PlanOptions::default().tolerance);
    path.windows(2)
        .filter(|w| !checker.motion_is_free(&w[0], &w[1], tolerance, &mut scratch, &mut 0))
        .find_map(|w| exact.path_contact(w, RESOLUTION))
}

/// The figures of a plan beside braco's: its length and planning time, and braco's.
pub fn measures(model: &Arc<CollisionModel>, case: &Case, result: &PlanResult) -> Vec<(String, f64)> {
    let Goal::Plan { start, goal, obstacle } = &case.goal else { return Vec::new() };
    let mut m = vec![("path_length".to_string(), path_length(&result.path)), ("planning_time".to_string(), result.planning_time)];
    if let Some((length, time)) = braco_plan(model, start, goal, obstacle.as_ref()) {
        m.push(("braco_path_length".into(), length));
        m.push(("braco_planning_time".into(), time));
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_case_blocks_the_straight_motion_and_braco_goes_around_it_on_the_exact_geometry() {
        let robot = braco_robot::Robot::load("arm_model").unwrap();
        let chain = Chain::new(&robot, None).unwrap();
        let model = Arc::new(CollisionModel::new(&robot, &Default::default()).unwrap());
        let cases = cases(&chain, &model, 4, 3);
        assert_eq!(cases.iter().filter(|c| c.category == Category::AroundBox).count(), 2);
        for c in &cases {
            let Goal::Plan { start, goal, obstacle } = &c.goal else { panic!() };
            let straight = PlanResult { path: vec![start.clone(), goal.clone()], ..Default::default() };
            let found = judge_path(&chain, &model, c, &straight);
            match c.category {
                Category::Free => assert!(found.is_empty(), "{found:?}"),
                _ => assert_eq!(found.iter().map(|f| f.problem).collect::<Vec<_>>(), [Problem::Collides], "{found:?}"),
            }
            let checker = Checker::new(model.clone(), &scene(obstacle.as_ref()));
            let plan = Planner::new(&checker, PlanOptions::default()).plan(start, goal).unwrap();
            let braco = PlanResult { path: plan.path, ..Default::default() };
            assert!(judge_path(&chain, &model, c, &braco).is_empty());
        }
    }
}
