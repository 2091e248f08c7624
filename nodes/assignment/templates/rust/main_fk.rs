//! {{NAME}}: the forward kinematics node of {{ROBOT}} (angles in, pose out, arm moved).
//!
//! Write `forward_kinematics` below; braco-assignment's harness does the rest (README.md
//! says how to run and grade it).

use braco_assignment::student::{serve_fk, Assignment, Matrix4};

/// The robot this node was written for (by `braco new node`).
const ASSIGNMENT: Assignment = Assignment { robot: "{{ROBOT_PATH}}", namespace: "{{NS}}", controllers: &[{{CONTROLLERS}}] };

// The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS_RS}}

/// The pose of `{{TIP}}` in `{{ROOT}}` for joint angles q = [{{Q_NAMES}}] (rad): the 4x4
/// homogeneous transform, the product of your Denavit-Hartenberg transforms, one per joint.
/// `Err("why")` refuses the goal with that reason.
fn forward_kinematics(q: &[f64]) -> Result<Matrix4<f64>, String> {
    let _ = q;
    Err("not implemented yet: write forward_kinematics in src/main.rs".into())
}

fn main() -> std::process::ExitCode {
    serve_fk(&ASSIGNMENT, forward_kinematics)
}
