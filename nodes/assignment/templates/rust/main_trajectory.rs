//! {{NAME}}: the trajectory node of {{ROBOT}} (joint-space trajectories through via points:
//! cubic, quintic, trapezoidal velocity).
//!
//! Write `cubic`, `quintic` and `trapezoidal` below; braco-assignment's harness does the rest
//! (README.md says how to run and grade it). Each returns the trajectory sampled every `dt`
//! seconds from t = 0 to its end, `(t, q, qd, qdd)` per sample (s, rad, rad/s, rad/s², one
//! value per joint), from via[0] to the last via point, at rest at both ends.

use braco_assignment::{
    student::Assignment,
    student_trajectory::{serve_trajectory, Sample, TrajectoryFns},
};

/// The robot this node was written for (by `braco new node`).
const ASSIGNMENT: Assignment = Assignment { robot: "{{ROBOT_PATH}}", namespace: "{{NS}}", controllers: &[{{CONTROLLERS}}] };

// The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS_RS}}

/// A cubic per segment: via[i] at times[i] (s), the velocity continuous at the via points.
fn cubic(via: &[Vec<f64>], times: &[f64], dt: f64) -> Result<Vec<Sample>, String> {
    let _ = (via, times, dt);
    Err("not implemented yet: write cubic in src/main.rs".into())
}

/// A quintic per segment: via[i] at times[i], velocity and acceleration continuous.
fn quintic(via: &[Vec<f64>], times: &[f64], dt: f64) -> Result<Vec<Sample>, String> {
    let _ = (via, times, dt);
    Err("not implemented yet: write quintic in src/main.rs".into())
}

/// Rest to rest through each via point, a trapezoidal velocity per segment, every joint
/// finishing together, as fast as `max_velocity` and `max_acceleration` (per joint) allow.
fn trapezoidal(via: &[Vec<f64>], max_velocity: &[f64], max_acceleration: &[f64], dt: f64) -> Result<Vec<Sample>, String> {
    let _ = (via, max_velocity, max_acceleration, dt);
    Err("not implemented yet: write trapezoidal in src/main.rs".into())
}

fn main() -> std::process::ExitCode {
    serve_trajectory(&ASSIGNMENT, TrajectoryFns { cubic, quintic, trapezoidal })
}
