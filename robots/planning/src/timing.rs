//! Time along a path: when the arm is at each point, within every joint's velocity and
//! acceleration limit.
//!
//! A planned path is straight in joint space between its waypoints, with corners at them. To
//! stay on it exactly the arm must stop at each corner (a corner has no finite-speed
//! crossing), so each straight motion is timed on its own, from rest to rest, as fast as the
//! limits allow: the path parameter s ∈ [0, 1] runs a trapezoid (or a triangle, when the
//! motion is too short to reach full speed) with ṡ ≤ min_i v_i / |Δq_i| and
//! s̈ ≤ min_i a_i / |Δq_i|, which is the time-optimal law along a straight line that starts and
//! ends at rest. The slowest joint sets the pace and the others keep step, so the arm does
//! not leave the line.
//!
//! The trajectory has four points per motion (its start, the end of speeding up, the start
//! of slowing down, its end) with positions and velocities: a cubic Hermite between them,
//! which is what a `JointTrajectoryController` does, reproduces the trapezoid exactly (a
//! cubic holds every quadratic).

use std::{collections::HashMap, path::Path};

use serde::Deserialize;

/// rad/s² (or m/s²) for a joint that no file gives an acceleration limit: braco's default.
/// URDF has no acceleration limit; MoveIt reads them from `joint_limits.yaml`.
pub const DEFAULT_ACCELERATION: f64 = 1.0;

/// Per planned joint, its velocity and acceleration limits.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    /// rad/s or m/s.
    pub velocity: Vec<f64>,
    /// rad/s² or m/s².
    pub acceleration: Vec<f64>,
}

/// A point of a timed trajectory (ROS's `trajectory_msgs/JointTrajectoryPoint`).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPoint {
    /// rad or m, per planned joint.
    pub positions: Vec<f64>,
    /// rad/s or m/s.
    pub velocities: Vec<f64>,
    /// s, from the trajectory's start.
    pub time_from_start: f64,
}

/// What is wrong with a `joint_limits.yaml`.
#[derive(Debug, thiserror::Error)]
pub enum LimitsError {
    /// The file cannot be read.
    #[error("cannot read {}: {source}", file.display())]
    Read {
        /// The file.
        file: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not the file's shape.
    #[error("{}: {message}", file.display())]
    Yaml {
        /// The file.
        file: std::path::PathBuf,
        /// serde's message, with the line.
        message: String,
    },
    /// A limit that is not a positive number.
    #[error("{}: joint `{joint}`: {what} is {value}; limits are positive", file.display())]
    NotPositive {
        /// The file.
        file: std::path::PathBuf,
        /// The joint.
        joint: String,
        /// `max_velocity` or `max_acceleration`.
        what: &'static str,
        /// The value.
        value: f64,
    },
}

/// MoveIt's `joint_limits.yaml`: `joint_limits: {name: {has_velocity_limits, max_velocity,
/// has_acceleration_limits, max_acceleration, ...}}`.
#[derive(Debug, Deserialize)]
struct JointLimitsFile {
    joint_limits: HashMap<String, JointLimitSpec>,
}

#[derive(Debug, Deserialize)]
struct JointLimitSpec {
    #[serde(default)]
    has_velocity_limits: bool,
    max_velocity: Option<f64>,
    #[serde(default)]
    has_acceleration_limits: bool,
    max_acceleration: Option<f64>,
}

impl JointLimits {
    /// The URDF's velocity limits of the planned joints (+∞ where it gives none) and the
    /// default acceleration.
    pub fn from_model(model: &crate::CollisionModel) -> JointLimits {
        let robot = model.robot_model();
        let velocity = model
            .joint_names()
            .iter()
            .map(|n| robot.joint(n).map(|j| j.limits.velocity).ok().filter(|v| *v > 0.0).unwrap_or(f64::INFINITY))
            .collect();
        JointLimits { velocity, acceleration: vec![DEFAULT_ACCELERATION; model.dof()] }
    }

    /// Overrides with a MoveIt `joint_limits.yaml`: a limit it gives (with its `has_…` flag
    /// set) replaces this one; joints it does not name keep theirs.
    pub fn with_file(mut self, path: &Path, names: &[String]) -> Result<JointLimits, LimitsError> {
        let text = std::fs::read_to_string(path).map_err(|source| LimitsError::Read { file: path.into(), source })?;
        let file: JointLimitsFile =
            serde_yaml_ng::from_str(&text).map_err(|e| LimitsError::Yaml { file: path.into(), message: e.to_string() })?;
        for (k, name) in names.iter().enumerate() {
            let Some(spec) = file.joint_limits.get(name) else { continue };
            let positive = |what: &'static str, value: f64| {
                if value.is_finite() && value > 0.0 {
                    Ok(value)
                } else {
                    Err(LimitsError::NotPositive { file: path.into(), joint: name.clone(), what, value })
                }
            };
            if let (true, Some(v)) = (spec.has_velocity_limits, spec.max_velocity) {
                self.velocity[k] = positive("max_velocity", v)?;
            }
            if let (true, Some(a)) = (spec.has_acceleration_limits, spec.max_acceleration) {
                self.acceleration[k] = positive("max_acceleration", a)?;
            }
        }
        Ok(self)
    }
}

/// The time-optimal rest-to-rest timing of a path of straight motions (see the module docs).
/// A path of one point gives one point at time 0.
pub fn time_path(path: &[Vec<f64>], limits: &JointLimits) -> Vec<TimedPoint> {
    let Some(first) = path.first() else { return Vec::new() };
    let rest = vec![0.0; first.len()];
    let mut out = vec![TimedPoint { positions: first.clone(), velocities: rest.clone(), time_from_start: 0.0 }];
    let mut t0 = 0.0;
    for w in path.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        // Largest ṡ and s̈ (1/s, 1/s²) that keep every joint within its limits.
        let (mut sdot, mut sddot) = (f64::INFINITY, f64::INFINITY);
        for (k, dk) in d.iter().enumerate() {
            if dk.abs() > 0.0 {
                sdot = sdot.min(limits.velocity[k] / dk.abs());
                sddot = sddot.min(limits.acceleration[k] / dk.abs());
            }
        }
        if !sddot.is_finite() {
            continue; // no motion
        }
        let at = |s: f64, v: f64, t: f64| TimedPoint {
            positions: a.iter().zip(&d).map(|(x, dk)| x + dk * s).collect(),
            velocities: d.iter().map(|dk| dk * v).collect(),
            time_from_start: t,
        };
        if sdot * sdot / sddot >= 1.0 {
            // A triangle: full speed is never reached.
            let ta = (1.0 / sddot).sqrt();
            out.push(at(0.5, sddot * ta, t0 + ta));
            t0 += 2.0 * ta;
        } else {
            let ta = sdot / sddot;
            let sa = sdot * ta / 2.0;
            let tc = (1.0 - 2.0 * sa) / sdot;
            out.push(at(sa, sdot, t0 + ta));
            out.push(at(1.0 - sa, sdot, t0 + ta + tc));
            t0 += 2.0 * ta + tc;
        }
        out.push(TimedPoint { positions: b.clone(), velocities: rest.clone(), time_from_start: t0 });
    }
    out
}

/// The positions at time `t` (s from the start) along timed points: a cubic Hermite between
/// neighbours (what a trajectory controller does), the first point before the start, the last
/// after the end.
pub fn sample(points: &[TimedPoint], t: f64) -> Vec<f64> {
    let Some(last) = points.last() else { return Vec::new() };
    if t >= last.time_from_start {
        return last.positions.clone();
    }
    let i = points.partition_point(|p| p.time_from_start <= t);
    if i == 0 {
        return points[0].positions.clone();
    }
    let (a, b) = (&points[i - 1], &points[i]);
    let h = b.time_from_start - a.time_from_start;
    let s = (t - a.time_from_start) / h;
    let (h00, h10, h01, h11) =
        (2.0 * s * s * s - 3.0 * s * s + 1.0, s * s * s - 2.0 * s * s + s, -2.0 * s * s * s + 3.0 * s * s, s * s * s - s * s);
    (0..a.positions.len())
        .map(|k| h00 * a.positions[k] + h10 * h * a.velocities[k] + h01 * b.positions[k] + h11 * h * b.velocities[k])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_motion_speeds_up_cruises_and_slows_down_within_the_limits() {
        let limits = JointLimits { velocity: vec![1.0, 2.0], acceleration: vec![2.0, 2.0] };
        let t = time_path(&[vec![0.0, 0.0], vec![4.0, 1.0]], &limits);
        assert_eq!(t.len(), 4);
        // Joint 0 is the slow one: 1 rad/s after 0.5 s over 0.25 rad, cruise 3.5 rad.
        assert!((t[1].time_from_start - 0.5).abs() < 1e-12);
        assert!((t[1].velocities[0] - 1.0).abs() < 1e-12 && (t[1].velocities[1] - 0.25).abs() < 1e-12);
        assert!((t[3].time_from_start - 4.5).abs() < 1e-12);
        assert_eq!(t[3].positions, vec![4.0, 1.0]);
    }

    #[test]
    fn sampling_the_points_gives_the_trapezoid_itself() {
        let limits = JointLimits { velocity: vec![1.0], acceleration: vec![2.0] };
        let t = time_path(&[vec![0.0], vec![2.0]], &limits);
        // Speeding up: q = a t^2 / 2 for t < 0.5 s; cruising at 1 rad/s after.
        assert!((sample(&t, 0.25)[0] - 0.0625).abs() < 1e-12);
        assert!((sample(&t, 1.0)[0] - 0.75).abs() < 1e-12);
        assert_eq!(sample(&t, 99.0), vec![2.0]);
        assert_eq!(sample(&t, -1.0), vec![0.0]);
    }

    #[test]
    fn a_short_motion_is_a_triangle() {
        let limits = JointLimits { velocity: vec![10.0], acceleration: vec![1.0] };
        let t = time_path(&[vec![0.0], vec![1.0]], &limits);
        assert_eq!(t.len(), 3);
        assert!((t[2].time_from_start - 2.0).abs() < 1e-12);
        assert!((t[1].velocities[0] - 1.0).abs() < 1e-12);
    }
}
