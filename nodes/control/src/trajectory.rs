//! Joint trajectories as ros_controllers' `joint_trajectory_controller` runs them: splines
//! through the points, a start from the current desired state, tolerances on the way and at
//! the goal.
//!
//! The spline of each segment depends on what its two ends give (as in ros_controllers'
//! `QuinticSplineSegment`): positions only → linear; positions and velocities → cubic
//! (Hermite); positions, velocities and accelerations → quintic. Before the first point's
//! time the trajectory starts from the state the arm was asked to be in when the trajectory
//! arrived; after the last it holds the last point.

/// One point in time: positions (rad, m) and optionally velocities and accelerations, in the
/// controller's joint order.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoint {
    /// s, simulated time.
    pub time: f64,
    /// rad or m.
    pub position: Vec<f64>,
    /// rad/s or m/s.
    pub velocity: Option<Vec<f64>>,
    /// rad/s² or m/s².
    pub acceleration: Option<Vec<f64>>,
}

/// The desired state at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// rad or m.
    pub position: Vec<f64>,
    /// rad/s or m/s.
    pub velocity: Vec<f64>,
    /// rad/s² or m/s².
    pub acceleration: Vec<f64>,
}

#[derive(Debug, Clone)]
struct Segment {
    t0: f64,
    t1: f64,
    /// Per joint: p(τ) = Σ c[k] τᵏ, τ = t − t0.
    coefs: Vec<[f64; 6]>,
}

/// A trajectory: splines between waypoints.
#[derive(Debug, Clone)]
pub struct Trajectory {
    segments: Vec<Segment>,
    start: Waypoint,
    end: Waypoint,
}

/// The coefficients of one joint's spline over `t` seconds (ros_controllers' formulas).
fn spline(p0: f64, v0: Option<f64>, a0: Option<f64>, p1: f64, v1: Option<f64>, a1: Option<f64>, t: f64) -> [f64; 6] {
    match (v0.zip(v1), a0.zip(a1)) {
        (Some((v0, v1)), Some((a0, a1))) => {
            let (t2, t3, t4, t5) = (t * t, t * t * t, t * t * t * t, t * t * t * t * t);
            [
                p0,
                v0,
                0.5 * a0,
                (-20.0 * p0 + 20.0 * p1 - 3.0 * a0 * t2 + a1 * t2 - 12.0 * v0 * t - 8.0 * v1 * t) / (2.0 * t3),
                (30.0 * p0 - 30.0 * p1 + 3.0 * a0 * t2 - 2.0 * a1 * t2 + 16.0 * v0 * t + 14.0 * v1 * t) / (2.0 * t4),
                (-12.0 * p0 + 12.0 * p1 - a0 * t2 + a1 * t2 - 6.0 * v0 * t - 6.0 * v1 * t) / (2.0 * t5),
            ]
        }
        (Some((v0, v1)), None) => {
            let (t2, t3) = (t * t, t * t * t);
            [p0, v0, (-3.0 * p0 + 3.0 * p1 - 2.0 * v0 * t - v1 * t) / t2, (2.0 * p0 - 2.0 * p1 + v0 * t + v1 * t) / t3, 0.0, 0.0]
        }
        _ => [p0, (p1 - p0) / t, 0.0, 0.0, 0.0, 0.0],
    }
}

fn eval(c: &[f64; 6], tau: f64) -> (f64, f64, f64) {
    let p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
    let v = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
    let a = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
    (p, v, a)
}

/// A trajectory that cannot be followed, and why (which point, which value).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct TrajectoryError(pub String);

impl Trajectory {
    /// A trajectory from `start` (the state to begin from, at its time) through `points`
    /// (absolute times, strictly after `start.time` and increasing, one value per joint).
    pub fn new(start: Waypoint, points: Vec<Waypoint>) -> Result<Trajectory, TrajectoryError> {
        let n = start.position.len();
        if points.is_empty() {
            return Err(TrajectoryError("the trajectory has no points".into()));
        }
        let mut prev = &start;
        let mut segments = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            if p.position.len() != n {
                return Err(TrajectoryError(format!("point {i} has {} positions for {n} joints", p.position.len())));
            }
            for (what, v) in [("velocities", &p.velocity), ("accelerations", &p.acceleration)] {
                if let Some(v) = v {
                    if v.len() != n {
                        return Err(TrajectoryError(format!("point {i} has {} {what} for {n} joints", v.len())));
                    }
                }
            }
            let all = p.position.iter().chain(p.velocity.iter().flatten()).chain(p.acceleration.iter().flatten());
            if let Some(bad) = all.clone().find(|v| !v.is_finite()) {
                return Err(TrajectoryError(format!("point {i} has a value that is not a finite number ({bad})")));
            }
            let dt = p.time - prev.time;
            if dt.is_nan() || dt <= 0.0 {
                return Err(TrajectoryError(format!(
                    "point {i}: time_from_start must increase from point to point (and the first be > 0); it goes from {:.4} to {:.4} s",
                    prev.time - start.time,
                    p.time - start.time
                )));
            }
            // Only a point that gives velocities has them; the start always has its own.
            let coefs = (0..n)
                .map(|j| {
                    let v = |w: &Waypoint| w.velocity.as_ref().map(|v| v[j]);
                    let a = |w: &Waypoint| w.acceleration.as_ref().map(|a| a[j]);
                    spline(prev.position[j], v(prev), a(prev), p.position[j], v(p), a(p), dt)
                })
                .collect();
            segments.push(Segment { t0: prev.time, t1: p.time, coefs });
            prev = p;
        }
        let end = points.last().cloned().unwrap_or_else(|| start.clone());
        Ok(Trajectory { segments, start, end })
    }

    /// s: when the last point is due.
    pub fn end_time(&self) -> f64 {
        self.end.time
    }

    /// The last point's positions.
    pub fn goal(&self) -> &[f64] {
        &self.end.position
    }

    /// The desired state at time `t`.
    pub fn sample(&self, t: f64) -> Sample {
        let n = self.start.position.len();
        if t <= self.start.time {
            return Sample { position: self.start.position.clone(), velocity: vec![0.0; n], acceleration: vec![0.0; n] };
        }
        let Some(seg) = self.segments.iter().find(|s| t < s.t1) else {
            return Sample { position: self.end.position.clone(), velocity: vec![0.0; n], acceleration: vec![0.0; n] };
        };
        let tau = t - seg.t0;
        let mut s = Sample { position: vec![0.0; n], velocity: vec![0.0; n], acceleration: vec![0.0; n] };
        for (j, c) in seg.coefs.iter().enumerate() {
            (s.position[j], s.velocity[j], s.acceleration[j]) = eval(c, tau);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(time: f64, p: f64, v: Option<f64>, a: Option<f64>) -> Waypoint {
        Waypoint { time, position: vec![p], velocity: v.map(|v| vec![v]), acceleration: a.map(|a| vec![a]) }
    }

    #[test]
    fn positions_only_give_straight_lines_through_the_points() {
        let t = Trajectory::new(wp(0.0, 0.0, Some(0.0), Some(0.0)), vec![wp(1.0, 1.0, None, None), wp(3.0, 0.0, None, None)]).unwrap();
        assert!((t.sample(0.5).position[0] - 0.5).abs() < 1e-12);
        assert!((t.sample(2.0).position[0] - 0.5).abs() < 1e-12);
        assert!((t.sample(2.0).velocity[0] + 0.5).abs() < 1e-12);
        assert_eq!(t.sample(10.0).position[0], 0.0);
    }

    #[test]
    fn a_cubic_meets_positions_and_velocities_at_both_ends() {
        let t = Trajectory::new(wp(1.0, 0.2, Some(0.1), None), vec![wp(3.0, 1.0, Some(-0.3), None)]).unwrap();
        let s0 = t.sample(1.0 + 1e-9);
        let s1 = t.sample(3.0 - 1e-9);
        assert!((s0.position[0] - 0.2).abs() < 1e-8 && (s0.velocity[0] - 0.1).abs() < 1e-6);
        assert!((s1.position[0] - 1.0).abs() < 1e-8 && (s1.velocity[0] + 0.3).abs() < 1e-6);
    }

    #[test]
    fn a_quintic_meets_accelerations_too() {
        let t = Trajectory::new(wp(0.0, 0.0, Some(0.0), Some(0.0)), vec![wp(2.0, 1.0, Some(0.5), Some(-1.0))]).unwrap();
        let s1 = t.sample(2.0 - 1e-9);
        assert!((s1.position[0] - 1.0).abs() < 1e-8);
        assert!((s1.velocity[0] - 0.5).abs() < 1e-6);
        assert!((s1.acceleration[0] + 1.0).abs() < 1e-5);
        // Rest to rest, symmetric: half way at half time.
        let r = Trajectory::new(wp(0.0, 0.0, Some(0.0), Some(0.0)), vec![wp(2.0, 1.0, Some(0.0), Some(0.0))]).unwrap();
        assert!((r.sample(1.0).position[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn times_that_do_not_increase_and_wrong_lengths_are_refused_with_the_point() {
        let e =
            Trajectory::new(wp(0.0, 0.0, None, None), vec![wp(1.0, 1.0, None, None), wp(1.0, 2.0, None, None)]).unwrap_err().to_string();
        assert!(e.contains("point 1") && e.contains("must increase"), "{e}");
        let bad = Waypoint { time: 1.0, position: vec![1.0, 2.0], velocity: None, acceleration: None };
        assert!(Trajectory::new(wp(0.0, 0.0, None, None), vec![bad]).unwrap_err().to_string().contains("2 positions for 1 joints"));
        assert!(Trajectory::new(wp(0.0, 0.0, None, None), vec![wp(1.0, f64::NAN, None, None)])
            .unwrap_err()
            .to_string()
            .contains("not a finite number"));
    }
}
