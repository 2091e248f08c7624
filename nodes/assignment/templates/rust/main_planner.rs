//! {{NAME}}: the planner of {{ROBOT}} (a path around the scene's obstacles, in joint space).
//!
//! Write `plan` below; braco-assignment's harness does the rest (README.md says how to run
//! and grade it).

use braco_assignment::{
    student::Assignment,
    student_planner::{serve_planner, Checks, Rng, StdRng},
};

/// The robot this node was written for (by `braco new node`).
const ASSIGNMENT: Assignment = Assignment { robot: "{{ROBOT_PATH}}", namespace: "{{NS}}", controllers: &[{{CONTROLLERS}}] };

// The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS_RS}}

/// A collision-free path from `start` to `goal` (joint values, rad): waypoints, `start` first
/// and `goal` last; the arm moves straight in joint space between two. `checks.is_free(q)` and
/// `checks.motion_is_free(a, b)` ask braco's kinematics node (the scene, the floor, the arm
/// itself); `rng` is seeded by the request (the same request, the same path). An RRT (or
/// RRT-Connect) with these is the classic answer; `Err("why")` when you find no path.
fn plan(start: &[f64], goal: &[f64], checks: &Checks, rng: &mut StdRng) -> Result<Vec<Vec<f64>>, String> {
    let _ = (start, goal, checks, rng.random::<f64>());
    Err("not implemented yet: write plan in src/main.rs".into())
}

fn main() -> std::process::ExitCode {
    serve_planner(&ASSIGNMENT, plan)
}
