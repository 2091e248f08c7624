//! {{NAME}}: the Jacobian node of {{ROBOT}} (its Jacobian at any joints, and the tip moved
//! along a straight line at a speed by resolved rate).
//!
//! Write `jacobian`, `manipulability` and `joint_velocities` below; braco-assignment's harness
//! does the rest (README.md says how to run and grade it).

use braco_assignment::{
    student::Assignment,
    student_jacobian::{serve_jacobian, DMatrix, JacobianFns, Vector3},
};

/// The robot this node was written for (by `braco new node`).
const ASSIGNMENT: Assignment = Assignment { robot: "{{ROBOT_PATH}}", namespace: "{{NS}}", controllers: &[{{CONTROLLERS}}] };

// The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS_RS}}

/// The geometric Jacobian of `{{TIP}}` in `{{ROOT}}` at q = [{{Q_NAMES}}] (rad): 6 rows (the
/// tip's linear velocity x, y, z in m/s, then its angular velocity x, y, z in rad/s, in the
/// base frame), {{DOF}} columns, one per joint. A revolute joint k whose axis is the unit
/// vector z_k through the point p_k has the column [z_k × (p_tip − p_k), z_k].
fn jacobian(q: &[f64]) -> Result<DMatrix<f64>, String> {
    let _ = q;
    Err("not implemented yet: write jacobian in src/main.rs".into())
}

/// Yoshikawa's manipulability of the linear rows: sqrt(det(Jv Jvᵀ)), Jv the first 3 rows.
fn manipulability(j: &DMatrix<f64>) -> Result<f64, String> {
    let _ = j;
    Err("not implemented yet: write manipulability in src/main.rs".into())
}

/// The joint velocities (rad/s) that move the tip at `v` (m/s, base frame): q̇ = Jv⁺ v.
/// When `manipulability(j)` is below `min_manipulability` ({{MIN_MANIPULABILITY}} for this
/// arm), return `Err("why")` instead: the arm stops where it is.
fn joint_velocities(j: &DMatrix<f64>, v: &Vector3<f64>, min_manipulability: f64) -> Result<Vec<f64>, String> {
    let _ = (j, v, min_manipulability);
    Err("not implemented yet: write joint_velocities in src/main.rs".into())
}

fn main() -> std::process::ExitCode {
    serve_jacobian(&ASSIGNMENT, JacobianFns { jacobian, manipulability, joint_velocities })
}
