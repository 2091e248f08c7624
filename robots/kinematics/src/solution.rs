//! What every IK solver answers with, and the helpers they share: the target, a solution
//! and its tolerances, why there is none, and the wrapping of angles by whole turns. The
//! solvers are in [`crate::ik`] and [`crate::ik6`]; both take these from here.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use smallvec::SmallVec;

use crate::{chain::Chain, KinematicsError};

/// What an IK query asks for: a tip position, and optionally an orientation (root frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// m.
    pub position: Vector3<f64>,
    /// None: position only.
    pub orientation: Option<UnitQuaternion<f64>>,
}

impl Target {
    /// A position-only target.
    pub fn position(x: f64, y: f64, z: f64) -> Self {
        Target { position: Vector3::new(x, y, z), orientation: None }
    }
    /// A full pose target.
    pub fn pose(pose: &Isometry3<f64>) -> Self {
        Target { position: pose.translation.vector, orientation: Some(pose.rotation) }
    }
}

/// Joint values, rad or m, chain order: up to eight without an allocation (an IK answer is
/// made in microseconds; a heap allocation per answer was a tenth of the closed form's time).
pub type Joints = SmallVec<[f64; 8]>;

/// One IK solution, confirmed by FK.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Solution {
    /// rad or m, chain order.
    pub q: Joints,
    /// The motion from the current joints it needs ([`motion`]: s at the joints' velocity
    /// limits); what [`Solver::solve_all`] orders by. 0 until it is set there.
    pub motion: f64,
    /// m, FK tip position minus the target.
    pub position_error: f64,
    /// rad (0 for a position-only target).
    pub rotation_error: f64,
    /// The branch: `front_up`, `front_down`, `back_up`, `back_down` (3-DOF geometric solver);
    /// the same with `_noflip` or `_flip` (6-DOF closed form, see [`crate::ik6`]); none
    /// (numerical solver).
    pub branch: Option<&'static str>,
    /// Numerical solver: random restarts used (0: the seed converged).
    pub restarts: usize,
    /// Numerical solver: iterations in all, over every attempt.
    pub iterations: usize,
    /// Closed form: the singularity the solution sits on, in words (a joint it leaves free
    /// was kept where it was).
    pub singular: Option<&'static str>,
}

/// Why IK gave no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The target is out of the arm's reach.
    #[error("the target is outside the workspace: {reason}")]
    OutsideWorkspace {
        /// Which bound it breaks, with numbers.
        reason: String,
    },
    /// Solutions exist, but none within the joint limits.
    #[error("every solution breaks a joint limit: {detail}")]
    JointLimits {
        /// The joint and value of the nearest one.
        detail: String,
    },
    /// The arm is at (or the target needs) a singular configuration the solver cannot leave.
    #[error("singular configuration: {0}")]
    Singular(String),
    /// The whole budget (iterations and restarts) ran out before the tolerance was met: the
    /// same target, seed and options always end so.
    #[error("no solution within tolerance after {restarts} restart(s), {iterations} iterations (the whole budget); best: {best_position_error:.2e} m, {best_rotation_error:.2e} rad")]
    Exhausted {
        /// Restarts tried.
        restarts: usize,
        /// Descent iterations, all attempts.
        iterations: usize,
        /// Best position error reached, m.
        best_position_error: f64,
        /// Best rotation error reached, rad.
        best_rotation_error: f64,
    },
    /// The request's time limit ([`crate::ik::NumericalOptions::time_limit`]) ended it
    /// before the budget did: on a busier machine it may end sooner.
    #[error("no solution within tolerance before the time limit of {limit_ms:.2} ms ended the request ({restarts} restart(s), {iterations} iterations); best: {best_position_error:.2e} m, {best_rotation_error:.2e} rad")]
    TimeLimit {
        /// The limit, ms.
        limit_ms: f64,
        /// Restarts tried.
        restarts: usize,
        /// Descent iterations, all attempts.
        iterations: usize,
        /// Best position error reached, m.
        best_position_error: f64,
        /// Best rotation error reached, rad.
        best_rotation_error: f64,
    },
    /// The solver does not apply to this chain.
    #[error("this solver does not apply: {0}")]
    NotApplicable(String),
    /// The query itself is wrong.
    #[error(transparent)]
    Input(#[from] KinematicsError),
}

/// Tolerances that define success (the TRAC-IK protocol's defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// m.
    pub position: f64,
    /// rad.
    pub rotation: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance { position: 1e-5, rotation: 1e-5 }
    }
}

/// Wraps an angle into the joint's limits by whole turns, if some turn fits.
pub(crate) fn fit_turns(v: f64, lower: f64, upper: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // The solver's angles are one atan2 plus at most a constant offset: a conditional turn
    // wraps them, and `rem_euclid` (a division) is kept for anything wider.
    let mut a = if v.abs() <= 3.0 * PI { v } else { (v + PI).rem_euclid(TAU) - PI };
    if a > PI {
        a -= TAU;
    } else if a < -PI {
        a += TAU;
    }
    if !lower.is_finite() {
        return a;
    }
    while a < lower - 1e-12 {
        a += TAU;
    }
    while a > upper + 1e-12 && a - TAU >= lower - 1e-12 {
        a -= TAU;
    }
    a
}

/// The angle equal to `v` by whole turns that is nearest to `current` within the limits
/// (`v` itself, wrapped into (−π, π], when no turn fits them): a joint never turns a full
/// revolution more than the target needs.
#[inline]
pub fn wrap_nearest(v: f64, current: f64, lower: f64, upper: f64) -> f64 {
    // Already the nearest (within half a turn) and inside the limits: most answers.
    if (v - current).abs() <= std::f64::consts::PI && v >= lower && v <= upper {
        v
    } else {
        wrap_turning(v, current, lower, upper)
    }
}

/// [`wrap_nearest`] where `v` itself is not the answer.
#[cold]
fn wrap_turning(v: f64, current: f64, lower: f64, upper: f64) -> f64 {
    use std::f64::consts::TAU;
    let mut best: Option<f64> = None;
    let base = v + whole_turns((current - v) / TAU) * TAU;
    for k in -1..=1 {
        let a = base + f64::from(k) * TAU;
        if a >= lower - 1e-12 && a <= upper + 1e-12 && best.is_none_or(|b| (a - current).abs() < (b - current).abs()) {
            best = Some(a.clamp(lower, upper));
        }
    }
    best.unwrap_or_else(|| fit_turns(v, lower, upper))
}

/// `x` rounded to the nearest integer, half away from zero, as `f64::round`, by a truncating
/// conversion: baseline x86-64 has no rounding instruction, and libm's `round` was 5 % of
/// the closed-form IK's instructions (it rounds every candidate's turns).
#[inline]
pub(crate) fn whole_turns(x: f64) -> f64 {
    // Beyond 2^52 every f64 is an integer already (and NaN passes through).
    if x.abs() < 4_503_599_627_370_496.0 {
        // Truncated, then a step away from zero if the (exact) remainder is half or more.
        let t = x as i64 as f64;
        if (x - t).abs() >= 0.5 {
            t + 1f64.copysign(x)
        } else {
            t
        }
    } else {
        x
    }
}

/// Why no candidate passed: the first limit one breaks, or the FK check.
pub(crate) fn limit_error<'a, Q: AsRef<[f64]>>(chain: &Chain, cands: impl IntoIterator<Item = (Q, &'a str)>) -> IkError {
    for (q, branch) in cands {
        if let Some((j, v)) = chain.joints().iter().zip(q.as_ref()).find(|(j, v)| **v < j.lower || **v > j.upper) {
            return IkError::JointLimits { detail: format!("{branch} needs {} = {v:.4}, outside [{}, {}]", j.name, j.lower, j.upper) };
        }
    }
    IkError::Singular("no branch passed the FK check".into())
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};

    use super::*;

    #[test]
    fn whole_turns_rounds_as_f64_round_does() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(4);
        let edges = [0.0, -0.0, 0.5, -0.5, 1.5, -2.5, 0.49999999999999994, 1e15 + 0.5, 4.6e15, -1e300, f64::INFINITY];
        for x in edges.into_iter().chain((0..10_000).map(|_| rng.random_range(-1e3..1e3))) {
            assert_eq!(whole_turns(x), x.round(), "{x}");
        }
        assert!(whole_turns(f64::NAN).is_nan());
    }
}
