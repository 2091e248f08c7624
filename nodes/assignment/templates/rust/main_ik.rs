//! {{NAME}}: the inverse kinematics node of {{ROBOT}} (a position in, every solution out, arm moved).
//!
//! Write `inverse_kinematics` below; braco-assignment's harness does the rest (README.md
//! says how to run and grade it).

use braco_assignment::student::{serve_ik, Assignment, Vector3};

/// The robot this node was written for (by `braco new node`).
const ASSIGNMENT: Assignment = Assignment { robot: "{{ROBOT_PATH}}", namespace: "{{NS}}", controllers: &[{{CONTROLLERS}}] };

// The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS_RS}}

/// Every set of joint angles [{{Q_NAMES}}] (rad) that puts `{{TIP}}` at `position` (m, in
/// `{{ROOT}}`): one per branch, each within the limits above and checked by your forward
/// kinematics. An empty list (or `Err("why")`) refuses the goal: the target is out of reach.
/// The solution nearest to the arm's current joints is carried out.
fn inverse_kinematics(position: &Vector3<f64>) -> Result<Vec<Vec<f64>>, String> {
    let _ = position;
    Err("not implemented yet: write inverse_kinematics in src/main.rs".into())
}

fn main() -> std::process::ExitCode {
    serve_ik(&ASSIGNMENT, inverse_kinematics)
}
