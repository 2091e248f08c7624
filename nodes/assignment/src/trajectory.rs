//! The trajectory assignment (the paper's "planejamento de trajetória"): the student's node
//! answers `P/trajectory/compute` (a [`TrajectoryGoal`]: via points, a profile, limits, a
//! step) with a [`JointTrajectory`] sampled every `dt`: positions, velocities and
//! accelerations from `t = 0` to the end.
//!
//! - [`cases`]: seeded, one profile per category: `cubic` and `quintic` at given times (a
//!   polynomial per segment), `trapezoidal` as fast as the limits allow (rest to rest per
//!   segment, every joint finishing together); each from rest to rest, through zero to two via
//!   points, and each starting where the one before ends (the arm carries them out one after
//!   the other without a move in between);
//! - [`judge_samples`]: the samples alone: at rest at both ends, through each via point (at
//!   its time), velocities that are the positions' derivative and accelerations the
//!   velocities', no jump in velocity (nor, for a quintic, in acceleration), and for the
//!   trapezoidal profile the limits and the duration against the time-optimal one
//!   ([`time_optimal`]);
//! - [`tracking_error`]: how far the arm's joints were from the samples while the robot's
//!   trajectory controller carried them out.
//!
//! All plain Rust: the run over Zenoh is `grader::grade_trajectory`.

use braco_kinematics::Chain;
use braco_msgs::{JointTrajectory, TrajectoryGoal};
use rand::{rngs::StdRng, Rng, SeedableRng};

use crate::{
    cases::{self, Case, Category, Goal},
    judge::{Finding, Problem},
};

/// s, the sampling step asked for.
pub const DT: f64 = 0.01;
/// rad/s², every joint's acceleration limit in the cases.
pub const MAX_ACCELERATION: f64 = 1.0;
/// Of the URDF's velocity limit (at most 1 rad/s): every joint's velocity limit in the cases.
pub const VELOCITY_SHARE: f64 = 0.5;
/// rad, how near a sample must be to a via point.
pub const AT_VIA: f64 = 1e-3;
/// rad/s, how still the ends must be.
pub const AT_REST: f64 = 1e-3;
/// rad: the largest distance between the arm's joints and the samples that counts as following.
pub const TRACKING: f64 = 0.05;

/// The limits of the cases for `chain`: (velocity, acceleration) per joint.
pub fn limits(chain: &Chain) -> (Vec<f64>, Vec<f64>) {
    let v =
        chain.joints().iter().map(|j| VELOCITY_SHARE * if j.velocity.is_finite() && j.velocity > 0.0 { j.velocity.min(1.0) } else { 1.0 });
    (v.collect(), vec![MAX_ACCELERATION; chain.dof()])
}

/// s, the time-optimal rest-to-rest move of `distance` under `v` and `a` (a trapezoidal
/// velocity, or a triangle when the limit speed is never reached).
pub fn rest_to_rest(distance: f64, v: f64, a: f64) -> f64 {
    let d = distance.abs();
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

/// s, the time-optimal trajectory through `via` stopping at each (every joint synchronised
/// on the slowest of each segment).
pub fn time_optimal(via: &[Vec<f64>], v: &[f64], a: &[f64]) -> f64 {
    via.windows(2).map(|w| (0..w[0].len()).map(|j| rest_to_rest(w[1][j] - w[0][j], v[j], a[j])).fold(0.0, f64::max)).sum()
}

/// `n` cases with `seed`: the three profiles in turn, from rest to rest through 0 to 2 via
/// points; the first from a random configuration, each next one from where the one before
/// ends, so that an arm carrying them out in turn is already at each start.
pub fn cases(chain: &Chain, n: usize, seed: u64) -> Vec<Case> {
    let mut rng = StdRng::seed_from_u64(seed);
    let (v, a) = limits(chain);
    let profiles = [Category::Cubic, Category::Quintic, Category::Trapezoidal];
    let mut out: Vec<Case> = Vec::with_capacity(n);
    for i in 0..n {
        let category = profiles[i % profiles.len()];
        let vias = rng.random_range(0..=2);
        let start = match out.last().map(|c| &c.goal) {
            Some(Goal::Trajectory(before)) => before.via.last().cloned().unwrap_or_default(),
            _ => cases::random_q(chain, &mut rng),
        };
        let mut via = vec![start];
        for _ in 0..=vias {
            let last = via.last().cloned().unwrap_or_default();
            let next = chain
                .joints()
                .iter()
                .zip(&last)
                .map(|(j, q)| {
                    let (lo, hi) = (j.lower.max(-std::f64::consts::PI), j.upper.min(std::f64::consts::PI));
                    let m = 0.05 * (hi - lo);
                    (q + rng.random_range(-0.4..0.4)).clamp(lo + m, hi - m)
                })
                .collect();
            via.push(next);
        }
        // Polynomials get 1.5 times each segment's time-optimal duration, to 0.1 s.
        let times = match category {
            Category::Trapezoidal => Vec::new(),
            _ => via
                .iter()
                .scan((0.0, None::<&Vec<f64>>), |(t, prev), q| {
                    if let Some(p) = prev {
                        *t += (15.0 * time_optimal(&[p.to_vec(), q.clone()], &v, &a)).ceil() / 10.0;
                    }
                    *prev = Some(q);
                    Some(*t)
                })
                .collect(),
        };
        let k = out.iter().filter(|c| c.category == category).count();
        let words = match vias {
            0 => "rest to rest".to_string(),
            1 => "through 1 via point".to_string(),
            n => format!("through {n} via points"),
        };
        let when = if times.is_empty() {
            "as fast as the limits allow".to_string()
        } else {
            format!("in {:.1} s", times.last().copied().unwrap_or(0.0))
        };
        let goal = TrajectoryGoal {
            id: String::new(),
            profile: category.as_str().to_string(),
            via,
            times,
            max_velocity: v.clone(),
            max_acceleration: a.clone(),
            dt: DT,
        };
        out.push(Case {
            id: format!("{}-{}", category.as_str(), k + 1),
            category,
            description: format!("{} {words}, {when}", category.as_str()),
            goal: Goal::Trajectory(goal),
        });
    }
    out
}

fn finding(problem: Problem, text: impl Into<String>) -> Finding {
    Finding { problem, text: text.into() }
}

/// One sample: s from the start, positions, velocities, accelerations.
type Sample<'a> = (f64, &'a [f64], &'a [f64], &'a [f64]);

/// The samples as (t, q, v, a) per point, or what is wrong with their shape.
fn samples(answer: &JointTrajectory, dof: usize) -> Result<Vec<Sample<'_>>, Finding> {
    let bad = |why: String| Err(finding(Problem::NotATrajectory, why));
    if answer.points.len() < 2 {
        return bad(format!("{} sample(s): sample the whole trajectory, every dt", answer.points.len()));
    }
    let mut out: Vec<Sample<'_>> = Vec::with_capacity(answer.points.len());
    for (k, p) in answer.points.iter().enumerate() {
        if p.positions.len() != dof || p.velocities.len() != dof || p.accelerations.len() != dof {
            return bad(format!(
                "sample {k} has {} positions, {} velocities and {} accelerations, not {dof} of each",
                p.positions.len(),
                p.velocities.len(),
                p.accelerations.len()
            ));
        }
        if !p.positions.iter().chain(&p.velocities).chain(&p.accelerations).all(|v| v.is_finite()) || !p.time_from_start.is_finite() {
            return bad(format!("sample {k} has NaN or infinity in it"));
        }
        if let Some((t, ..)) = out.last() {
            if p.time_from_start <= *t {
                return bad(format!("sample {k} is at {:.3} s, not after the one before ({t:.3} s)", p.time_from_start));
            }
        }
        out.push((p.time_from_start, p.positions.as_slice(), p.velocities.as_slice(), p.accelerations.as_slice()));
    }
    if out[0].0.abs() > 1e-9 {
        return bad(format!("the first sample is at {:.3} s: start at t = 0", out[0].0));
    }
    Ok(out)
}

fn fmt_v(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "))
}

fn far(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Judges the samples answered for `goal`. Empty: right.
pub fn judge_samples(chain: &Chain, goal: &TrajectoryGoal, answer: &JointTrajectory) -> Vec<Finding> {
    let dof = chain.dof();
    let names = chain.joint_names();
    let s = match samples(answer, dof) {
        Ok(s) => s,
        Err(f) => return vec![f],
    };
    let mut out = Vec::new();
    let (first, last) = (s[0], s[s.len() - 1]);
    let (start, goal_q) = (&goal.via[0], &goal.via[goal.via.len() - 1]);
    if far(first.1, start) > AT_VIA || far(last.1, goal_q) > AT_VIA {
        out.push(finding(
            Problem::MissesVia,
            format!(
                "it runs from {} to {}, not from the start {} to the goal {}",
                fmt_v(first.1),
                fmt_v(last.1),
                fmt_v(start),
                fmt_v(goal_q)
            ),
        ));
        return out;
    }
    if far(first.2, &vec![0.0; dof]) > AT_REST || far(last.2, &vec![0.0; dof]) > AT_REST {
        out.push(finding(
            Problem::NotAtRest,
            format!("it starts at {} rad/s and ends at {} rad/s: a trajectory starts and ends at rest", fmt_v(first.2), fmt_v(last.2)),
        ));
    }
    // Each via point: at its time (polynomials), or passed at rest (trapezoidal).
    for (i, via) in goal.via.iter().enumerate().skip(1).take(goal.via.len().saturating_sub(2)) {
        let passed = match goal.times.get(i) {
            Some(&t) => s.iter().min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs())).map(|p| (p.0, far(p.1, via))),
            None => s.iter().map(|p| (p.0, far(p.1, via) + far(p.2, &vec![0.0; dof]))).min_by(|a, b| a.1.total_cmp(&b.1)),
        };
        if let Some((t, off)) = passed.filter(|(_, off)| *off > AT_VIA) {
            let how = if goal.times.is_empty() {
                "stopping there (rest to rest per segment)".to_string()
            } else {
                format!("at {:.2} s", goal.times[i])
            };
            out.push(finding(
                Problem::MissesVia,
                format!("via point {i} {} is missed by {off:.4} rad (nearest at {t:.2} s): pass it {how}", fmt_v(via)),
            ));
        }
    }
    if let Some(&end) = goal.times.last() {
        if (last.0 - end).abs() > goal.dt.max(1e-6) {
            out.push(finding(Problem::MissesVia, format!("it ends at {:.2} s, not at the last via point's time {end:.2} s", last.0)));
        }
    }
    // Derivatives and jumps, joint by joint.
    let quintic = goal.profile == "quintic";
    for j in 0..dof {
        let a_max = s.iter().map(|p| p.3[j].abs()).fold(goal.max_acceleration.get(j).copied().unwrap_or(0.0), f64::max);
        let mut said = (false, false, false);
        for w in s.windows(2) {
            let ((t0, q0, v0, a0), (t1, q1, v1, a1)) = (w[0], w[1]);
            let h = t1 - t0;
            if !said.0 && (v1[j] - v0[j]).abs() > 1.5 * h * a_max + 1e-4 {
                out.push(finding(
                    Problem::VelocityJump,
                    format!(
                        "the velocity of `{}` jumps from {:.3} to {:.3} rad/s at {t0:.2} s: keep it continuous at the via points (a polynomial per segment, its end velocity the next one's start)",
                        names[j], v0[j], v1[j]
                    ),
                ));
                said.0 = true;
            }
            if !said.1 && (q1[j] - q0[j] - h * (v0[j] + v1[j]) / 2.0).abs() > 1e-4 + h * h * (a1[j] - a0[j]).abs() {
                out.push(finding(
                    Problem::WrongDerivative,
                    format!(
                        "at {t0:.2} s `{}` moves {:.5} rad in {h:.3} s, but its velocities say {:.5}: the velocities must be the positions' derivative",
                        names[j],
                        q1[j] - q0[j],
                        h * (v0[j] + v1[j]) / 2.0
                    ),
                ));
                said.1 = true;
            }
            if quintic && !said.2 && (a1[j] - a0[j]).abs() > 0.25 * a_max + 1e-3 {
                out.push(finding(
                    Problem::AccelerationJump,
                    format!(
                        "the acceleration of `{}` jumps from {:.3} to {:.3} rad/s² at {t0:.2} s: a quintic keeps it continuous too (its end acceleration the next segment's start)",
                        names[j], a0[j], a1[j]
                    ),
                ));
                said.2 = true;
            }
        }
    }
    if goal.profile == "trapezoidal" {
        for (j, name) in names.iter().enumerate() {
            let (v, a) = (s.iter().map(|p| p.2[j].abs()).fold(0.0, f64::max), s.iter().map(|p| p.3[j].abs()).fold(0.0, f64::max));
            let (vl, al) = (goal.max_velocity[j], goal.max_acceleration[j]);
            if v > 1.01 * vl + 1e-6 || a > 1.01 * al + 1e-6 {
                out.push(finding(
                    Problem::OverLimits,
                    format!("`{name}` reaches {v:.3} rad/s and {a:.3} rad/s², its limits are {vl} rad/s and {al} rad/s²"),
                ));
            }
        }
        let best = time_optimal(&goal.via, &goal.max_velocity, &goal.max_acceleration);
        if out.is_empty() && last.0 > 1.05 * best + goal.dt {
            out.push(finding(
                Problem::SlowerThanOptimal,
                format!(
                    "it takes {:.2} s; the time-optimal one, rest to rest per segment with the slowest joint at its limits, takes {best:.2} s",
                    last.0
                ),
            ));
        }
    }
    out
}

/// The trajectory's positions at `t` (s), between its samples (linearly).
pub fn at(answer: &JointTrajectory, t: f64) -> Option<Vec<f64>> {
    let p = &answer.points;
    let k = p.partition_point(|x| x.time_from_start <= t);
    match (k.checked_sub(1).and_then(|i| p.get(i)), p.get(k)) {
        (Some(a), Some(b)) => {
            let f = (t - a.time_from_start) / (b.time_from_start - a.time_from_start);
            Some(a.positions.iter().zip(&b.positions).map(|(x, y)| x + f * (y - x)).collect())
        }
        (Some(a), None) => Some(a.positions.clone()),
        (None, Some(b)) => Some(b.positions.clone()),
        (None, None) => None,
    }
}

/// rad, the largest distance between the arm's joints (`measured`: s from the trajectory's
/// start, joints) and the samples while the controller carried them out, and when.
pub fn tracking_error(answer: &JointTrajectory, measured: &[(f64, Vec<f64>)]) -> (f64, f64) {
    measured
        .iter()
        .filter_map(|(t, q)| at(answer, *t).map(|d| (far(q, &d), *t)))
        .fold((0.0, 0.0), |best, x| if x.0 > best.0 { x } else { best })
}

/// The finding for a tracking error, if it is one.
pub fn judge_tracking(error: (f64, f64), controller: &str, status: &str) -> Option<Finding> {
    (error.0 > TRACKING || !status.starts_with("succeeded")).then(|| {
        finding(
            Problem::PoorTracking,
            format!(
                "carried out by `{controller}`, the arm was {:.3} rad from it at {:.2} s (at most {TRACKING}), and the controller said `{status}`: a trajectory the arm can follow is smooth and within its limits",
                error.0, error.1
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use braco_msgs::JointTrajectoryPoint;

    fn arm() -> Chain {
        Chain::new(&braco_robot::Robot::load("arm_model").unwrap(), None).unwrap()
    }

    /// braco's own trapezoidal profile of one segment per joint, synchronised, sampled.
    fn trapezoid(goal: &TrajectoryGoal, slow: f64) -> JointTrajectory {
        let (q0, q1) = (&goal.via[0], &goal.via[1]);
        let dof = q0.len();
        let t = slow * time_optimal(&goal.via, &goal.max_velocity, &goal.max_acceleration);
        // Each joint: the same duration T, acceleration time from v = d / (T - ta), a = v / ta.
        let profile = |j: usize, s: f64| -> (f64, f64, f64) {
            let d = q1[j] - q0[j];
            let a = goal.max_acceleration[j];
            // ta from d = a ta (T - ta): the smaller root.
            let disc = (t * t - 4.0 * d.abs() / a).max(0.0);
            let ta = (t - disc.sqrt()) / 2.0;
            let (v, acc) = if ta > 0.0 { (d / (t - ta), d / (t - ta) / ta) } else { (0.0, 0.0) };
            if s < ta {
                (q0[j] + acc * s * s / 2.0, acc * s, acc)
            } else if s < t - ta {
                (q0[j] + acc * ta * ta / 2.0 + v * (s - ta), v, 0.0)
            } else {
                let r = t - s;
                (q1[j] - acc * r * r / 2.0, acc * r, -acc)
            }
        };
        let n = (t / goal.dt).ceil() as usize;
        let points = (0..=n)
            .map(|k| {
                let s = (k as f64 * goal.dt).min(t);
                let p: Vec<(f64, f64, f64)> = (0..dof).map(|j| profile(j, s)).collect();
                let end = k == n;
                JointTrajectoryPoint {
                    positions: p.iter().map(|x| x.0).collect(),
                    velocities: p.iter().map(|x| if end { 0.0 } else { x.1 }).collect(),
                    accelerations: p.iter().map(|x| x.2).collect(),
                    effort: vec![],
                    time_from_start: s,
                }
            })
            .collect();
        JointTrajectory { joint_names: vec![], points, ..Default::default() }
    }

    #[test]
    fn the_time_optimal_rest_to_rest_move_is_a_trapezoid_or_a_triangle() {
        assert!((rest_to_rest(1.0, 0.5, 1.0) - 2.5).abs() < 1e-12, "1 m at 0.5 m/s, 1 m/s²: 0.5 s up, 1.5 s coasting, 0.5 s down");
        assert!((rest_to_rest(0.16, 0.5, 1.0) - 0.8).abs() < 1e-12, "too short to reach 0.5 m/s: a triangle");
    }

    #[test]
    fn braco_s_trapezoid_passes_and_a_slower_one_is_told_the_optimal_duration() {
        let chain = arm();
        let (v, a) = limits(&chain);
        let goal = TrajectoryGoal {
            profile: "trapezoidal".into(),
            via: vec![vec![0.0, 0.0, 0.0], vec![0.8, -0.3, 0.5]],
            max_velocity: v,
            max_acceleration: a,
            dt: DT,
            ..Default::default()
        };
        let found = judge_samples(&chain, &goal, &trapezoid(&goal, 1.0));
        assert!(found.is_empty(), "{found:?}");
        let slow = judge_samples(&chain, &goal, &trapezoid(&goal, 1.5));
        assert_eq!(slow.iter().map(|f| f.problem).collect::<Vec<_>>(), [Problem::SlowerThanOptimal], "{slow:?}");
        let fast = judge_samples(&chain, &goal, &trapezoid(&goal, 0.8));
        assert!(fast.iter().any(|f| f.problem == Problem::OverLimits), "{fast:?}");
    }

    #[test]
    fn cases_cover_the_three_profiles_and_the_same_seed_gives_the_same_cases() {
        let chain = arm();
        let c = cases(&chain, 9, 4);
        for category in [Category::Cubic, Category::Quintic, Category::Trapezoidal] {
            assert_eq!(c.iter().filter(|x| x.category == category).count(), 3);
        }
        for x in &c {
            let Goal::Trajectory(g) = &x.goal else { panic!() };
            assert!(g.via.iter().all(|q| chain.within_limits(q, 0.0)));
            assert_eq!(g.times.is_empty(), x.category == Category::Trapezoidal);
        }
        assert_eq!(c, cases(&chain, 9, 4));
    }

    #[test]
    fn each_case_starts_where_the_one_before_ends() {
        let c = cases(&arm(), 12, 5);
        let via = |x: &Case| match &x.goal {
            Goal::Trajectory(g) => g.via.clone(),
            _ => panic!("not a trajectory case"),
        };
        for w in c.windows(2) {
            assert_eq!(via(&w[0]).last(), via(&w[1]).first(), "{} then {}", w[0].id, w[1].id);
        }
    }
}
