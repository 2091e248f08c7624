//! The Jacobian assignment (the paper's "cinemática jacobiana"): the student's node answers
//! `P/jacobian/compute` (a [`Jacobian`] at joint positions: 6 × n, root frame, at the tip,
//! linear rows first) and carries out `P/velocity/goal` (a tip velocity held for a time:
//! resolved rate, `q̇ = J⁺ v`), stopping near a singularity with a reason.
//!
//! - [`cases`]: seeded, by category: the Jacobian at zero, random, near-singular and
//!   singular poses; a straight line at a speed from a well-conditioned pose; a line that
//!   runs the arm out to its stretched singularity;
//! - [`judge_jacobian`]: column by column against braco's, each mistake named (a column's
//!   sign, the tip's frame instead of the base's, the linear part about the wrong point, the
//!   angular rows first), and the manipulability;
//! - [`judge_line`]: the line the simulated arm's tip actually followed (from
//!   `P/joint_states`, through braco's FK): its deviation, how far it went, its direction,
//!   and, into the singularity, a stop with a reason before it;
//! - [`resolved_rate`]: braco's own resolved rate, plain Rust with the time step passed in,
//!   which keeps only the cases it can carry out itself (or, into the singularity, the ones
//!   where it must stop).

use braco_kinematics::Chain;
use braco_msgs::{Jacobian, MotionResult, MotionStatus};
use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use rand::{rngs::StdRng, Rng, SeedableRng};

use crate::{
    cases::{self, Case, Category, Goal},
    judge::{Finding, Problem},
};

/// m/s, the tip's speed along a line case.
pub const SPEED: f64 = 0.05;
/// s, how long a line case holds its velocity (the tip goes 5 cm).
pub const LINE_DURATION: f64 = 1.0;
/// The manipulability below which a node stops, as a fraction of the arm's largest (over
/// braco's 64 seeded sample poses): given to the student (robot.json, the README). Near the
/// stretched pose a joint's rate grows as 1 / sin of the elbow angle; at 10 % of the best,
/// one 20 ms step of a 50 mm/s line turns the elbow by well under the angle left to the
/// singularity (arm_model: 0.03 rad of 0.08), so a node that checks before each step stops
/// short of it; at 5 % a step can jump past it.
pub const FLOOR_FRACTION: f64 = 0.1;
/// rad/s: a line case's joints go no faster than this (braco's own resolved rate checks):
/// the position controllers of the course's arms follow it within a few millimetres at the tip.
pub const LINE_RATE: f64 = 0.3;
/// s, braco's own resolved-rate step when it checks a case (the joint_states rate, 50 Hz).
pub const STEP: f64 = 0.02;

/// How near counts as right.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    /// m/s or rad/s per unit joint velocity: a Jacobian entry against braco's.
    pub entry: f64,
    /// The manipulability, relative (plus 1e-9 absolute).
    pub manipulability: f64,
    /// m: the largest distance from the line of the tip where the node's commands put it
    /// (braco's FK of the joint commands it sent).
    pub deviation: f64,
    /// m: the largest distance from the line of the arm's tip as it moved (its controllers
    /// lag a moving command; a PID on effort strays a few millimetres, up to 15 on this arm).
    pub tracking: f64,
    /// Of the line's length: how far short of, or past, its end the commands may go.
    pub progress: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        // 1e-4 is far above float error, far below a slip (a wrong column moves entries by
        // a link length, ~0.1). A right node's commands, q̇ = Jv⁺ v integrated by Euler steps
        // at 50 Hz with no feedback, drift off the line by up to 1.1 mm over 5 cm on
        // arm_model (seeds 1 to 6); a wrong Jacobian, by centimetres. The arm's own tip
        // strayed up to 15.7 mm over those 120 lines, most under 3 mm.
        Tolerance { entry: 1e-4, manipulability: 1e-2, deviation: 3e-3, tracking: 25e-3, progress: 0.1 }
    }
}

/// The manipulability's absolute tolerance: at a singular pose `det(Jv Jvᵀ)` is float noise
/// (~1e-16), whose square root is ~1e-8.
const MANIPULABILITY_NOISE: f64 = 1e-6;

/// The floor of `chain`: [`FLOOR_FRACTION`] of its largest manipulability.
pub fn floor(chain: &Chain) -> f64 {
    FLOOR_FRACTION * cases::typical_manipulability(chain)
}

/// braco's Jacobian (6 × n) and manipulability at `q`.
pub fn braco(chain: &Chain, q: &[f64]) -> (Matrix6xX<f64>, f64) {
    let mut j = Matrix6xX::zeros(chain.dof());
    chain.jacobian_into(q, &mut j);
    let jv = j.fixed_rows::<3>(0);
    (j.clone(), (jv * jv.transpose()).determinant().max(0.0).sqrt())
}

/// How braco's resolved rate ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RateEnd {
    /// The whole duration, at joints `q`; `fastest`: rad/s (or m/s), the fastest joint rate on the way.
    Done { q: Vec<f64>, fastest: f64 },
    /// Stopped at step `k` (s = k × [`STEP`]): the manipulability fell below the floor.
    Singular { at: f64, q: Vec<f64> },
    /// Stopped: a joint would pass its limit.
    Limit { at: f64, joint: String },
}

/// braco's own resolved rate from `q0`: the tip at `linear` (m/s, root frame) for `duration`
/// s, in steps of `dt` s, `q̇ = Jv⁺ v` on the linear rows; stopping below `floor`.
pub fn resolved_rate(chain: &Chain, q0: &[f64], linear: [f64; 3], duration: f64, dt: f64, floor: f64) -> RateEnd {
    let v = DVector::from_column_slice(&linear);
    let mut q = q0.to_vec();
    let mut fastest = 0f64;
    let steps = (duration / dt).round() as usize;
    for k in 0..steps {
        let (j, m) = braco(chain, &q);
        if m < floor {
            return RateEnd::Singular { at: k as f64 * dt, q };
        }
        let jv = DMatrix::from_fn(3, chain.dof(), |r, c| j[(r, c)]);
        let Ok(pinv) = jv.clone().pseudo_inverse(1e-12) else { return RateEnd::Singular { at: k as f64 * dt, q } };
        let qdot = pinv * &v;
        fastest = fastest.max(qdot.amax());
        for (i, (qi, w)) in q.iter_mut().zip(qdot.iter()).enumerate() {
            *qi += w * dt;
            let joint = &chain.joints()[i];
            if *qi < joint.lower || *qi > joint.upper {
                return RateEnd::Limit { at: k as f64 * dt, joint: joint.name.clone() };
            }
        }
    }
    RateEnd::Done { q, fastest }
}

/// `n` cases with `seed`: each category at least once when `n` allows (zero, near-singular,
/// singular, line, into the singularity), the rest random.
pub fn cases(chain: &Chain, n: usize, seed: u64) -> Vec<Case> {
    let mut rng = StdRng::seed_from_u64(seed);
    let floor = floor(chain);
    let shares = [
        (Category::Zero, 0.0),
        (Category::NearSingular, 0.15),
        (Category::Singular, 0.1),
        (Category::Line, 0.25),
        (Category::IntoSingularity, 0.1),
    ];
    let mut out: Vec<Case> = Vec::with_capacity(n);
    let push = |out: &mut Vec<Case>, category: Category, made: Option<(String, Goal)>| {
        if let Some((description, goal)) = made {
            let k = out.iter().filter(|c| c.category == category).count();
            out.push(Case { id: format!("{}-{}", category.as_str(), k + 1), category, description, goal });
        }
    };
    for (category, share) in shares {
        let count = ((n as f64 * share).round() as usize).max(1).min(n.saturating_sub(out.len()));
        for _ in 0..count {
            let made = make(chain, category, floor, &mut rng);
            push(&mut out, category, made);
        }
    }
    while out.len() < n {
        let made = make(chain, Category::Random, floor, &mut rng);
        push(&mut out, Category::Random, made);
    }
    out
}

fn make(chain: &Chain, category: Category, floor: f64, rng: &mut StdRng) -> Option<(String, Goal)> {
    match category {
        Category::Zero => {
            let q = chain.joints().iter().map(|j| 0f64.clamp(j.lower, j.upper)).collect();
            Some(("every joint at 0".into(), Goal::Jacobian(q)))
        }
        Category::Random => Some(("joints drawn inside their limits".into(), Goal::Jacobian(cases::random_q(chain, rng)))),
        Category::Singular => cases::stretched(chain, rng).map(|(d, q)| (d, Goal::Jacobian(q))),
        Category::NearSingular => {
            let (d, mut q) = cases::stretched(chain, rng)?;
            // 0.05 rad off the stretched pose: the manipulability small, the Jacobian well defined.
            let i = q.iter().position(|v| *v == 0.0).unwrap_or(0);
            q[i] = if chain.joints()[i].upper >= 0.05 { 0.05 } else { -0.05 };
            Some((format!("{d}, then 0.05 rad off it"), Goal::Jacobian(q)))
        }
        Category::Line => (0..256).find_map(|_| {
            let q = cases::random_q(chain, rng);
            if braco(chain, &q).1 < 2.0 * floor {
                return None;
            }
            let d = loop {
                let d = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
                if d.norm() > 0.2 && d.norm() <= 1.0 {
                    break d.normalize() * SPEED;
                }
            };
            let linear = [d.x, d.y, d.z];
            // Kept if braco itself goes the whole line, well clear of the floor, no joint
            // faster than LINE_RATE (which its controllers track within the tolerance).
            let clear = resolved_rate(chain, &q, linear, LINE_DURATION, STEP, 2.0 * floor);
            matches!(clear, RateEnd::Done { fastest, .. } if fastest <= LINE_RATE).then(|| {
                (
                    format!("5 cm at {:.0} mm/s along ({:.2}, {:.2}, {:.2})", SPEED * 1e3, d.x / SPEED, d.y / SPEED, d.z / SPEED),
                    Goal::Line { start: q, linear, duration: LINE_DURATION },
                )
            })
        }),
        Category::IntoSingularity => (0..64).find_map(|_| {
            let q = cases::random_q(chain, rng);
            if braco(chain, &q).1 < 2.0 * floor {
                return None;
            }
            // Outward from the shoulder: the arm stretches until it can go no further.
            let (shoulder, reach) = cases::reach(chain);
            let out = (chain.fk_unchecked(&q).translation.vector - shoulder).normalize() * SPEED;
            let linear = [out.x, out.y, out.z];
            let duration = (2.0 * reach / SPEED).ceil();
            match resolved_rate(chain, &q, linear, duration, STEP, floor) {
                // Held half as long again as braco takes to stop: a node that does not stop
                // goes on pushing past the stretched pose for a while.
                RateEnd::Singular { at, .. } if at > 0.2 => Some((
                    format!("outward from the shoulder at {:.0} mm/s: braco stops near the stretched pose after {at:.1} s", SPEED * 1e3),
                    Goal::Line { start: q, linear, duration: (1.5 * at + 0.5).ceil() },
                )),
                _ => None,
            }
        }),
        _ => None,
    }
}

fn finding(problem: Problem, text: impl Into<String>) -> Finding {
    Finding { problem, text: text.into() }
}

/// The student's matrix as 6 × n, or what is wrong with its shape.
fn matrix_of(answer: &Jacobian, dof: usize) -> Result<Matrix6xX<f64>, Finding> {
    if answer.matrix.len() != 6 * dof {
        return Err(finding(
            Problem::NotAJacobian,
            format!(
                "the matrix has {} numbers, not 6 × {dof} = {} (6 rows: vx, vy, vz, ωx, ωy, ωz; a column per joint)",
                answer.matrix.len(),
                6 * dof
            ),
        ));
    }
    if !answer.matrix.iter().all(|v| v.is_finite()) {
        return Err(finding(Problem::NotAJacobian, "the matrix has NaN or infinity in it"));
    }
    Ok(Matrix6xX::from_fn(dof, |r, c| answer.matrix[r * dof + c]))
}

fn close(a: &Matrix6xX<f64>, b: &Matrix6xX<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol
}

fn part_close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol
}

/// Judges a Jacobian answered at `q`. Empty: right.
pub fn judge_jacobian(chain: &Chain, q: &[f64], answer: &Jacobian, tol: &Tolerance) -> Vec<Finding> {
    if answer.message.to_lowercase().contains("not implemented") {
        return vec![finding(Problem::NotImplemented, answer.message.clone())];
    }
    if !answer.message.is_empty() {
        return vec![finding(Problem::RefusedReachable, format!("no Jacobian: \"{}\"", answer.message))];
    }
    let n = chain.dof();
    let yours = match matrix_of(answer, n) {
        Ok(m) => m,
        Err(f) => return vec![f],
    };
    let (right, m) = braco(chain, q);
    let mut out = Vec::new();
    if !close(&yours, &right, tol.entry) {
        out.extend(explain(chain, q, &yours, &right, tol.entry));
    } else if (answer.manipulability - m).abs() > tol.manipulability * m + MANIPULABILITY_NOISE {
        out.push(finding(
            Problem::WrongManipulability,
            format!(
                "the manipulability is {:.6}, braco's {m:.6}: it is sqrt(det(Jv Jvᵀ)) of the three linear rows (Yoshikawa)",
                answer.manipulability
            ),
        ));
    }
    out
}

/// What makes `yours` differ from `right`, in words.
fn explain(chain: &Chain, q: &[f64], yours: &Matrix6xX<f64>, right: &Matrix6xX<f64>, tol: f64) -> Vec<Finding> {
    let n = chain.dof();
    let names = chain.joint_names();
    // The angular rows first.
    let mut swapped = right.clone();
    swapped.fixed_rows_mut::<3>(0).copy_from(&right.fixed_rows::<3>(3));
    swapped.fixed_rows_mut::<3>(3).copy_from(&right.fixed_rows::<3>(0));
    if close(yours, &swapped, tol) {
        return vec![finding(
            Problem::RowsSwapped,
            "your rows are the angular velocity first: braco's (as KDL's and the Robotics Toolbox's) are vx, vy, vz, then ωx, ωy, ωz",
        )];
    }
    // In the tip's frame.
    let r = chain.fk_unchecked(q).rotation.to_rotation_matrix();
    let mut local = right.clone();
    for c in 0..n {
        let lin = r.transpose() * right.fixed_view::<3, 1>(0, c).into_owned();
        let ang = r.transpose() * right.fixed_view::<3, 1>(3, c).into_owned();
        local.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
        local.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
    }
    if close(yours, &local, tol) {
        return vec![finding(
            Problem::TipFrame,
            "your Jacobian is in the tip's frame: braco's is in the base frame (rotate each column's parts by the tip's orientation, or build the axes z_k in the base frame)",
        )];
    }
    // Column by column: the joint's axis z and origin p in the base frame, and the tip.
    let mut out = Vec::new();
    for (c, joint) in names.iter().enumerate().take(n) {
        let (yl, ya) = (yours.fixed_view::<3, 1>(0, c).into_owned(), yours.fixed_view::<3, 1>(3, c).into_owned());
        let (rl, ra) = (right.fixed_view::<3, 1>(0, c).into_owned(), right.fixed_view::<3, 1>(3, c).into_owned());
        let (lin_ok, ang_ok) = (part_close(&yl, &rl, tol), part_close(&ya, &ra, tol));
        if lin_ok && ang_ok {
            continue;
        }
        if part_close(&yl, &-rl, tol) && part_close(&ya, &-ra, tol) {
            out.push(finding(
                Problem::ColumnSign,
                format!("column {c} (`{joint}`) has the wrong sign: check that joint's axis direction (its z in your DH frames)"),
            ));
            continue;
        }
        if ang_ok && !lin_ok {
            let z = ra;
            let text = match point_slip(chain, q, c, &yl, &rl, &z, tol) {
                Some(why) => format!("column {c} (`{joint}`): the linear part is {why}"),
                None => format!(
                    "column {c} (`{joint}`): the linear part is about the wrong point: ({:.3}, {:.3}, {:.3}), braco's ({:.3}, {:.3}, {:.3}) = z_k × (p_tip − p_k)",
                    yl.x, yl.y, yl.z, rl.x, rl.y, rl.z
                ),
            };
            out.push(finding(Problem::WrongPoint, text));
            continue;
        }
        out.push(finding(
            Problem::WrongColumn,
            format!(
                "column {c} (`{joint}`): {}; yours ({}), braco's ({})",
                if lin_ok { "the angular part is not the joint's axis z_k in the base frame" } else { "both parts are wrong" },
                fmt6(&yl, &ya),
                fmt6(&rl, &ra)
            ),
        ));
    }
    out
}

/// Which wrong point a column's linear part `yl` is taken about (braco's: `rl` = z × (p_tip −
/// p_k)), in words; none if no slip braco knows of gives it.
fn point_slip(chain: &Chain, q: &[f64], k: usize, yl: &Vector3<f64>, rl: &Vector3<f64>, z: &Vector3<f64>, tol: f64) -> Option<String> {
    let tip = chain.fk_unchecked(q).translation.vector;
    // The origin of the frame after joint j: a point on its axis (as braco's columns take it).
    let origin = |j: usize| (chain.fk_unchecked(&q[..=j]) * chain.tip_offset().inverse()).translation.vector;
    let p_k = origin(k);
    let names = chain.joint_names();
    if part_close(yl, &-rl, tol) {
        return Some("the cross product the wrong way round: it is z_k × (p_tip − p_k), not (p_tip − p_k) × z_k".into());
    }
    if part_close(yl, &z.cross(&tip), tol) {
        return Some("z_k × p_tip: the joint's position p_k is left out; use z_k × (p_tip − p_k)".into());
    }
    if chain.tip_offset().translation.vector.norm() > 1e-6 {
        let last = origin(chain.dof() - 1);
        if part_close(yl, &z.cross(&(last - p_k)), tol) {
            return Some(format!("taken to the last joint, not to the tip `{}`: the tool's offset is left out of p_tip", chain.tip_name()));
        }
    }
    for j in (0..chain.dof()).filter(|&j| j != k) {
        if part_close(yl, &z.cross(&(tip - origin(j))), tol) {
            return Some(format!(
                "about the axis of `{}`, not its own: p_k is a point on joint k's own axis (in DH, the origin of the frame before it)",
                names[j]
            ));
        }
    }
    if part_close(yl, &Vector3::zeros(), tol) {
        return Some("zero: a revolute joint's column is z_k × (p_tip − p_k), not only z_k".into());
    }
    None
}

fn fmt6(l: &Vector3<f64>, a: &Vector3<f64>) -> String {
    [l.x, l.y, l.z, a.x, a.y, a.z].iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ")
}

/// The tip's path while a line case ran: (s of simulated time since the goal, joints).
pub type Path = Vec<(f64, Vec<f64>)>;

/// Judges a line case: the node's result, the joint commands it sent (`commanded`) and the
/// path the arm took (`measured`, from the goal until it came to rest after the result).
/// Empty: right.
pub fn judge_line(
    chain: &Chain,
    case: &Case,
    result: &MotionResult,
    measured: &Path,
    commanded: &Path,
    floor: f64,
    tol: &Tolerance,
) -> Vec<Finding> {
    let Goal::Line { start, linear, duration } = &case.goal else { return Vec::new() };
    let into = case.category == Category::IntoSingularity;
    let message = result.message.trim();
    match result.status {
        MotionStatus::Rejected if message.to_lowercase().contains("not implemented") => {
            return vec![finding(Problem::NotImplemented, message.to_string())]
        }
        MotionStatus::Rejected => return vec![finding(Problem::RefusedReachable, format!("refused a line braco follows: \"{message}\""))],
        _ => {}
    }
    let mut out = Vec::new();
    let v = Vector3::from(*linear);
    let dir = v.normalize();
    let p0 = chain.fk_unchecked(start).translation.vector;
    // Each path's tip, from where the line starts.
    let tips = |path: &Path| -> Vec<Vector3<f64>> { path.iter().map(|(_, q)| chain.fk_unchecked(q).translation.vector - p0).collect() };
    let off = |tips: &[Vector3<f64>]| tips.iter().map(|d| (d - dir * d.dot(&dir)).norm()).fold(0.0, f64::max);
    let (sent, went) = (tips(commanded), tips(measured));
    let Some(&end) = sent.last() else {
        return vec![finding(Problem::NotThere, "no joint commands came while the line ran: send them to the position controllers")];
    };
    let progress = end.dot(&dir);
    if end.norm() > 0.005 && end.angle(&dir) > 30f64.to_radians() {
        out.push(finding(
            Problem::WrongDirection,
            format!(
                "your commands took the tip {:.0}° off the line's direction ({:.1} mm along it): a sign or an axis in your Jacobian, or the velocity's",
                end.angle(&dir).to_degrees(),
                progress * 1e3
            ),
        ));
    } else if !into && off(&sent) > tol.deviation {
        out.push(finding(
            Problem::OffTheLine,
            format!(
                "your commands took the tip {:.1} mm off the line (at most {:.0} mm): q̇ = Jv⁺ v, with the linear rows of J",
                off(&sent) * 1e3,
                tol.deviation * 1e3
            ),
        ));
    } else if !into && off(&went) > tol.tracking {
        // (Into the singularity, the arm stops from its fastest: its controllers' overshoot
        // then takes the tip off the line by centimetres, which says nothing of the node.)
        out.push(finding(
            Problem::OffTheLine,
            format!(
                "the arm's tip strayed {:.1} mm from the line (at most {:.0} mm), though your commands kept to it",
                off(&went) * 1e3,
                tol.tracking * 1e3
            ),
        ));
    }
    let lowest = commanded.iter().map(|(_, q)| braco(chain, q).1).fold(f64::INFINITY, f64::min);
    if into {
        if result.status == MotionStatus::Succeeded {
            out.push(finding(
                Problem::RanIntoSingularity,
                format!(
                    "the line runs the arm out to its stretched pose, and it answered `succeeded`: stop when the manipulability falls below {floor:.2e}, and say why (your commands reached {lowest:.2e})"
                ),
            ));
        } else if message.is_empty() {
            out.push(finding(Problem::RefusedWithoutReason, "stopped, but the result's message is empty: say why (near a singularity)"));
        }
        if lowest < 0.25 * floor {
            out.push(finding(
                Problem::RanIntoSingularity,
                format!("your commands took the arm to a manipulability of {lowest:.2e}, below a quarter of the floor {floor:.2e}: stop before the singularity"),
            ));
        }
        return out;
    }
    if result.status != MotionStatus::Succeeded {
        out.push(finding(Problem::Failed, format!("ended `{:?}`: \"{message}\"", result.status)));
        return out;
    }
    let length = v.norm() * duration;
    if out.is_empty() && (progress - length).abs() > tol.progress * length {
        out.push(finding(
            Problem::WrongSpeed,
            format!(
                "your commands took the tip {:.1} mm of the line's {:.1} mm: it holds {:.0} mm/s for {duration} s (q̇ integrated with the joint_states' time step)",
                progress * 1e3,
                length * 1e3,
                v.norm() * 1e3
            ),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Chain {
        Chain::new(&braco_robot::Robot::load("arm_model").unwrap(), None).unwrap()
    }

    fn answer(chain: &Chain, j: &Matrix6xX<f64>, m: f64) -> Jacobian {
        let n = chain.dof();
        Jacobian { matrix: (0..6 * n).map(|k| j[(k / n, k % n)]).collect(), manipulability: m, ..Default::default() }
    }

    #[test]
    fn the_right_jacobian_passes_and_each_slip_is_named() {
        let chain = arm();
        let q = [0.3, 0.6, -0.9];
        let (right, m) = braco(&chain, &q);
        let tol = Tolerance::default();
        assert!(judge_jacobian(&chain, &q, &answer(&chain, &right, m), &tol).is_empty());
        let problems = |j: &Matrix6xX<f64>, m: f64| {
            judge_jacobian(&chain, &q, &answer(&chain, j, m), &tol).iter().map(|f| f.problem).collect::<Vec<_>>()
        };
        let mut sign = right.clone();
        sign.column_mut(1).neg_mut();
        assert_eq!(problems(&sign, m), [Problem::ColumnSign]);
        let mut swapped = right.clone();
        swapped.fixed_rows_mut::<3>(0).copy_from(&right.fixed_rows::<3>(3));
        swapped.fixed_rows_mut::<3>(3).copy_from(&right.fixed_rows::<3>(0));
        assert_eq!(problems(&swapped, m), [Problem::RowsSwapped]);
        // z_k × p_tip: the joint's position left out.
        let mut left_out = right.clone();
        let tip = chain.fk_unchecked(&q).translation.vector;
        for c in 0..3 {
            let z = right.fixed_view::<3, 1>(3, c).into_owned();
            left_out.fixed_view_mut::<3, 1>(0, c).copy_from(&z.cross(&tip));
        }
        let found = judge_jacobian(&chain, &q, &answer(&chain, &left_out, m), &tol);
        // The first joint's axis passes through the base's origin: its column is right as it is.
        assert!(!found.is_empty() && found.iter().all(|f| f.problem == Problem::WrongPoint && f.text.contains("left out")), "{found:?}");
        assert_eq!(problems(&right, 2.0 * m + 0.1), [Problem::WrongManipulability]);
        let r = chain.fk_unchecked(&q).rotation.to_rotation_matrix();
        let mut local = right.clone();
        for c in 0..3 {
            let (l, a) = (r.transpose() * right.fixed_view::<3, 1>(0, c), r.transpose() * right.fixed_view::<3, 1>(3, c));
            local.fixed_view_mut::<3, 1>(0, c).copy_from(&l);
            local.fixed_view_mut::<3, 1>(3, c).copy_from(&a);
        }
        assert_eq!(problems(&local, m), [Problem::TipFrame]);
    }

    #[test]
    fn line_cases_are_lines_braco_follows_and_the_singular_ones_stop_it() {
        let chain = arm();
        let cases = cases(&chain, 20, 7);
        assert_eq!(cases.len(), 20);
        let floor = floor(&chain);
        for c in &cases {
            if let Goal::Line { start, linear, duration } = &c.goal {
                let end = resolved_rate(&chain, start, *linear, *duration, STEP, floor);
                match c.category {
                    Category::Line => assert!(matches!(end, RateEnd::Done { fastest, .. } if fastest <= LINE_RATE), "{}: {end:?}", c.id),
                    _ => assert!(matches!(end, RateEnd::Singular { .. }), "{}: {end:?}", c.id),
                }
            }
        }
        for category in
            [Category::Zero, Category::NearSingular, Category::Singular, Category::Line, Category::IntoSingularity, Category::Random]
        {
            assert!(cases.iter().any(|c| c.category == category), "no {category:?} case");
        }
        assert_eq!(cases, super::cases(&chain, 20, 7), "the same seed, the same cases");
    }
}
