//! One answer judged against braco's kinematics, with what went wrong in words a student
//! understands.

use braco_kinematics::Chain;
use braco_msgs::{MotionResult, MotionStatus, Pose};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

use crate::cases::{self, Case, Category, Goal};

/// How near counts as right.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    /// m: a pose's or a solution's position against braco's FK.
    pub position: f64,
    /// rad: a pose's orientation against braco's FK.
    pub orientation: f64,
    /// rad or m: the measured joints against the goal.
    pub joints: f64,
    /// m: where the arm ended against the IK target.
    pub reached: f64,
    /// rad: two solutions are the same branch.
    pub branch: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        // 1 mm and 0.01 rad (0.6°): well above float error, far below any real mistake.
        Tolerance { position: 1e-3, orientation: 1e-2, joints: 1e-2, reached: 5e-3, branch: 1e-3 }
    }
}

/// What the grader got for a case.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// A result with the case's id, and the key it came on.
    Answered { result: Box<MotionResult>, key: String },
    /// Nothing with the case's id within `waited` s.
    NoAnswer { waited: f64 },
    /// Only payloads that are not a MotionResult came on the result key.
    Garbage { reason: String },
    /// Not sent: the node had stopped (why).
    NotRun { reason: String },
}

/// A kind of mistake: the report counts them, a test looks for them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Problem {
    NoAnswer,
    Garbage,
    NotRun,
    WrongNamespace,
    NotImplemented,
    RefusedReachable,
    RefusedWithoutReason,
    AnsweredUnreachable,
    AnsweredOutOfLimits,
    WrongSign,
    Degrees,
    WrongPose,
    WrongOrientation,
    MissesTarget,
    OutsideLimits,
    MissingBranch,
    NotNearest,
    NotThere,
    DidNotSettle,
    Failed,
    NotAJacobian,
    ColumnSign,
    RowsSwapped,
    TipFrame,
    WrongPoint,
    WrongColumn,
    WrongManipulability,
    OffTheLine,
    WrongDirection,
    WrongSpeed,
    RanIntoSingularity,
    NotATrajectory,
    NotAtRest,
    MissesVia,
    VelocityJump,
    AccelerationJump,
    WrongDerivative,
    OverLimits,
    SlowerThanOptimal,
    PoorTracking,
    NotAPath,
    NotFromStart,
    MissesGoal,
    Collides,
}

impl Problem {
    /// As the report's table names it.
    pub fn label(self) -> &'static str {
        match self {
            Problem::NoAnswer => "no answer",
            Problem::Garbage => "not a MotionResult",
            Problem::NotRun => "not run",
            Problem::WrongNamespace => "wrong namespace",
            Problem::NotImplemented => "not implemented",
            Problem::RefusedReachable => "refused a reachable goal",
            Problem::RefusedWithoutReason => "refused without a reason",
            Problem::AnsweredUnreachable => "answered an unreachable target",
            Problem::AnsweredOutOfLimits => "moved beyond a limit",
            Problem::WrongSign => "a sign on one joint",
            Problem::Degrees => "degrees for radians",
            Problem::WrongPose => "wrong pose",
            Problem::WrongOrientation => "wrong orientation",
            Problem::MissesTarget => "solution misses the target",
            Problem::OutsideLimits => "solution outside the limits",
            Problem::MissingBranch => "missing branch",
            Problem::NotNearest => "not the nearest solution",
            Problem::NotThere => "arm not there",
            Problem::DidNotSettle => "did not settle",
            Problem::Failed => "failed",
            Problem::NotAJacobian => "not a 6 × n matrix",
            Problem::ColumnSign => "a column's sign",
            Problem::RowsSwapped => "angular rows first",
            Problem::TipFrame => "in the tip's frame",
            Problem::WrongPoint => "linear part about the wrong point",
            Problem::WrongColumn => "wrong column",
            Problem::WrongManipulability => "wrong manipulability",
            Problem::OffTheLine => "off the line",
            Problem::WrongDirection => "wrong direction",
            Problem::WrongSpeed => "wrong speed",
            Problem::RanIntoSingularity => "ran into the singularity",
            Problem::NotATrajectory => "not a sampled trajectory",
            Problem::NotAtRest => "not at rest at the ends",
            Problem::MissesVia => "misses a via point",
            Problem::VelocityJump => "a jump in velocity",
            Problem::AccelerationJump => "a jump in acceleration",
            Problem::WrongDerivative => "velocities not the derivative",
            Problem::OverLimits => "over the limits",
            Problem::SlowerThanOptimal => "slower than time-optimal",
            Problem::PoorTracking => "the arm could not follow it",
            Problem::NotAPath => "not a path",
            Problem::NotFromStart => "not from the start",
            Problem::MissesGoal => "misses the goal",
            Problem::Collides => "collides",
        }
    }
}

/// One thing wrong with an answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    pub problem: Problem,
    /// What, in words, with the numbers.
    pub text: String,
}

fn finding(problem: Problem, text: impl Into<String>) -> Finding {
    Finding { problem, text: text.into() }
}

/// A pose message as an isometry.
pub fn iso(p: &Pose) -> Isometry3<f64> {
    let o = p.orientation;
    let q = Quaternion::new(o.w, o.x, o.y, o.z);
    let rotation = if q.norm() > 1e-9 { UnitQuaternion::from_quaternion(q) } else { UnitQuaternion::identity() };
    Isometry3::from_parts(Translation3::new(p.position.x, p.position.y, p.position.z), rotation)
}

fn fmt_v(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>().join(", "))
}

fn fmt_p(p: &Vector3<f64>) -> String {
    format!("({:.3}, {:.3}, {:.3}) m", p.x, p.y, p.z)
}

/// A likely cause when joint values `q` give `wanted` through a simple slip instead: one
/// joint's sign, or degrees taken for radians. `what`: how the values came to be.
fn explain(chain: &Chain, q: &[f64], wanted: &Vector3<f64>, tol: f64, what: &str) -> Option<Finding> {
    let hits = |x: &[f64]| (chain.fk_unchecked(x).translation.vector - wanted).norm() <= tol;
    let names = chain.joint_names();
    for i in 0..q.len() {
        let mut f = q.to_vec();
        f[i] = -f[i];
        if q[i].abs() > 1e-3 && hits(&f) {
            return Some(finding(
                Problem::WrongSign,
                format!(
                    "{what} matches braco's with the sign of `{}` flipped: check that joint's axis direction (or its θ in your DH table)",
                    names[i]
                ),
            ));
        }
    }
    let deg: Vec<f64> = q.iter().map(|v| v.to_radians()).collect();
    let rad: Vec<f64> = q.iter().map(|v| v.to_degrees()).collect();
    if hits(&deg) || hits(&rad) {
        return Some(finding(
            Problem::Degrees,
            format!("{what} is what degrees taken for radians give: braco's angles are radians, in and out"),
        ));
    }
    None
}

/// Judges an answer to `case`; `start`: the joints when the goal was sent. Empty: passed.
pub fn judge(chain: &Chain, case: &Case, start: &[f64], outcome: &Outcome, expected_key: &str, tol: &Tolerance) -> Vec<Finding> {
    let (result, key) = match outcome {
        Outcome::Answered { result, key } => (result, key),
        Outcome::NoAnswer { waited } => {
            return vec![finding(Problem::NoAnswer, format!("no result with id `{}` within {waited:.1} s", case.id))]
        }
        Outcome::Garbage { reason } => return vec![finding(Problem::Garbage, format!("on {expected_key}: {reason}"))],
        Outcome::NotRun { reason } => return vec![finding(Problem::NotRun, reason.clone())],
    };
    let mut out = Vec::new();
    if key != expected_key {
        out.push(finding(
            Problem::WrongNamespace,
            format!("answered on {key}, not on {expected_key}: use the namespace you are given (--namespace, or $BRACO_NAMESPACE)"),
        ));
    }
    let refused = result.status == MotionStatus::Rejected;
    if case.category.must_refuse() {
        if refused && result.message.trim().is_empty() {
            out.push(finding(Problem::RefusedWithoutReason, "refused, but the result's message is empty: say why"));
        } else if !refused {
            let (problem, what) = match (&case.goal, case.category) {
                (_, Category::OutOfLimits) => (Problem::AnsweredOutOfLimits, "a goal outside the joint limits"),
                _ => (Problem::AnsweredUnreachable, "a target beyond the arm's reach"),
            };
            out.push(finding(
                problem,
                format!("{what} ({}) was answered `{:?}`: refuse it, with the reason", case.description, result.status),
            ));
        }
        return out;
    }
    match result.status {
        MotionStatus::Rejected if result.message.to_lowercase().contains("not implemented") => {
            out.push(finding(Problem::NotImplemented, result.message.clone()));
            return out;
        }
        MotionStatus::Rejected => {
            out.push(finding(Problem::RefusedReachable, format!("refused a goal braco reaches: \"{}\"", result.message)));
            return out;
        }
        MotionStatus::TimedOut => out.push(finding(Problem::DidNotSettle, format!("the arm did not settle: \"{}\"", result.message))),
        MotionStatus::Preempted | MotionStatus::Aborted => {
            out.push(finding(Problem::Failed, format!("ended `{:?}`: \"{}\"", result.status, result.message)));
            return out;
        }
        MotionStatus::Succeeded => {}
    }
    match &case.goal {
        Goal::Joints(q) => judge_fk(chain, q, result, tol, &mut out),
        Goal::Position(p) => judge_ik(chain, case.category, p, start, result, tol, &mut out),
        // Judged by `crate::jacobian`, with the arm's path.
        Goal::Jacobian(_) | Goal::Line { .. } | Goal::Trajectory(_) | Goal::Plan { .. } => {}
    }
    out
}

fn judge_fk(chain: &Chain, q: &[f64], r: &MotionResult, tol: &Tolerance, out: &mut Vec<Finding>) {
    let braco = chain.fk_unchecked(q);
    let yours = iso(&r.predicted);
    let (b, y) = (braco.translation.vector, yours.translation.vector);
    let off = (b - y).norm();
    if off > tol.position {
        let slip = explain(chain, q, &y, tol.position, "your pose");
        out.push(slip.unwrap_or_else(|| {
            finding(Problem::WrongPose, format!("your pose is {:.1} mm from braco's: {} instead of {}", off * 1e3, fmt_p(&y), fmt_p(&b)))
        }));
    } else {
        let angle = braco.rotation.angle_to(&yours.rotation);
        if angle > tol.orientation {
            out.push(finding(
                Problem::WrongOrientation,
                format!("position right, orientation {:.1}° off: check the rotation part of your transforms (α, θ)", angle.to_degrees()),
            ));
        }
    }
    there(chain, q, &r.measured, tol, out);
}

/// The arm really where the goal put it: measured joints against the goal's.
fn there(chain: &Chain, goal: &[f64], measured: &[f64], tol: &Tolerance, out: &mut Vec<Finding>) {
    if measured.len() != goal.len() {
        out.push(finding(Problem::NotThere, format!("the result's measured joints {} are not {} values", fmt_v(measured), goal.len())));
        return;
    }
    let names = chain.joint_names();
    if let Some(i) = (0..goal.len()).max_by(|&a, &b| (measured[a] - goal[a]).abs().total_cmp(&(measured[b] - goal[b]).abs())) {
        if (measured[i] - goal[i]).abs() > tol.joints {
            out.push(finding(
                Problem::NotThere,
                format!("the arm is not there: `{}` measured {:.4}, goal {:.4}", names[i], measured[i], goal[i]),
            ));
        }
    }
}

fn wrapped(a: f64, b: f64) -> f64 {
    (a - b).sin().atan2((a - b).cos()).abs()
}

fn same(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| wrapped(*x, *y) <= tol)
}

fn judge_ik(chain: &Chain, category: Category, p: &[f64; 3], start: &[f64], r: &MotionResult, tol: &Tolerance, out: &mut Vec<Finding>) {
    let target = Vector3::from(*p);
    let mut solutions = r.solutions.clone();
    if solutions.is_empty() && !r.commanded.is_empty() {
        solutions.push(r.commanded.clone());
    }
    if solutions.is_empty() {
        out.push(finding(Problem::Failed, "succeeded, but with no solution and nothing commanded"));
        return;
    }
    let mut valid = Vec::new();
    for (k, s) in solutions.iter().enumerate() {
        if s.len() != chain.dof() {
            out.push(finding(Problem::MissesTarget, format!("solution {k} {} has {} angles, the arm {}", fmt_v(s), s.len(), chain.dof())));
            continue;
        }
        let tip = chain.fk_unchecked(s).translation.vector;
        let miss = (tip - target).norm();
        if miss > tol.position {
            let slip = explain(chain, s, &target, tol.position, &format!("solution {k} {}", fmt_v(s)));
            out.push(slip.unwrap_or_else(|| {
                finding(
                    Problem::MissesTarget,
                    format!(
                        "solution {k} {} misses the target by {:.1} mm (braco's FK puts the tip at {})",
                        fmt_v(s),
                        miss * 1e3,
                        fmt_p(&tip)
                    ),
                )
            }));
            continue;
        }
        if !chain.within_limits(s, 1e-6) {
            let (name, v, lo, hi) = chain
                .joints()
                .iter()
                .zip(s)
                .find(|(j, v)| **v < j.lower - 1e-6 || **v > j.upper + 1e-6)
                .map(|(j, v)| (j.name.clone(), *v, j.lower, j.upper))
                .unwrap_or_default();
            out.push(finding(
                Problem::OutsideLimits,
                format!("solution {k} {} reaches the target but `{name}` = {v:.3} is outside [{lo}, {hi}]: leave it out", fmt_v(s)),
            ));
            continue;
        }
        valid.push(s.clone());
    }
    // Branches: on the first joint's axis there are infinitely many, so only reaching counts.
    let braco = cases::braco_solutions(chain, *p, start);
    let mut nearest_missing = false;
    if category != Category::Singular {
        let missing: Vec<_> = braco.iter().filter(|b| !valid.iter().any(|s| same(s, &b.q, tol.branch))).collect();
        if !missing.is_empty() {
            nearest_missing = missing.iter().any(|m| std::ptr::eq(*m, &braco[0]));
            let names: Vec<String> = missing.iter().map(|m| format!("{} {}", m.branch.unwrap_or("a branch"), fmt_v(&m.q))).collect();
            out.push(finding(
                Problem::MissingBranch,
                format!(
                    "found {} of the {} solutions braco finds; missing: {}",
                    braco.len() - missing.len(),
                    braco.len(),
                    names.join(", ")
                ),
            ));
        }
    }
    if let (Some(best), false) = (braco.first(), nearest_missing || r.commanded.is_empty() || category == Category::Singular) {
        let d = |q: &[f64]| q.iter().zip(start).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        if !same(&r.commanded, &best.q, tol.branch) && d(&r.commanded) > d(&best.q) + tol.branch {
            out.push(finding(
                Problem::NotNearest,
                format!("carried out {}, but {} is nearer to where the arm was ({})", fmt_v(&r.commanded), fmt_v(&best.q), fmt_v(start)),
            ));
        }
    }
    if r.measured.len() == chain.dof() {
        let reached = chain.fk_unchecked(&r.measured).translation.vector;
        let off = (reached - target).norm();
        if off > tol.reached {
            out.push(finding(
                Problem::NotThere,
                format!("the arm ended {:.1} mm from the target (measured joints {})", off * 1e3, fmt_v(&r.measured)),
            ));
        }
    } else {
        out.push(finding(Problem::NotThere, format!("the result's measured joints {} are not {} values", fmt_v(&r.measured), chain.dof())));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Chain {
        Chain::new(&braco_robot::Robot::load("arm_model").unwrap(), None).unwrap()
    }

    fn answered(r: MotionResult) -> Outcome {
        Outcome::Answered { result: Box::new(r), key: "arm_model/fk/result".into() }
    }

    fn fk_case(q: &[f64]) -> Case {
        Case { id: "random-1".into(), category: Category::Random, description: String::new(), goal: Goal::Joints(q.to_vec()) }
    }

    #[test]
    fn a_pose_with_one_joint_s_sign_flipped_is_named_with_that_joint() {
        let chain = arm();
        let q = [0.4, 0.7, -0.5];
        let flipped = [0.4, -0.7, -0.5];
        let r = MotionResult { predicted: (&chain.fk_unchecked(&flipped)).into(), measured: q.to_vec(), ..Default::default() };
        let f = judge(&chain, &fk_case(&q), &q, &answered(r), "arm_model/fk/result", &Tolerance::default());
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(f[0].problem, Problem::WrongSign);
        assert!(f[0].text.contains("`00_to_01`"), "{}", f[0].text);
    }

    #[test]
    fn the_right_pose_with_the_arm_there_passes_and_degrees_are_named() {
        let chain = arm();
        let q = [0.4, 0.7, -0.5];
        let right = MotionResult { predicted: (&chain.fk_unchecked(&q)).into(), measured: q.to_vec(), ..Default::default() };
        assert!(judge(&chain, &fk_case(&q), &q, &answered(right), "arm_model/fk/result", &Tolerance::default()).is_empty());
        let deg: Vec<f64> = q.iter().map(|v| v.to_radians()).collect();
        let wrong = MotionResult { predicted: (&chain.fk_unchecked(&deg)).into(), measured: q.to_vec(), ..Default::default() };
        let f = judge(&chain, &fk_case(&q), &q, &answered(wrong), "arm_model/fk/result", &Tolerance::default());
        assert_eq!(f.iter().map(|f| f.problem).collect::<Vec<_>>(), [Problem::Degrees]);
    }

    #[test]
    fn an_answer_on_another_key_is_the_wrong_namespace() {
        let chain = arm();
        let q = [0.1, 0.2, 0.3];
        let r = MotionResult { predicted: (&chain.fk_unchecked(&q)).into(), measured: q.to_vec(), ..Default::default() };
        let outcome = Outcome::Answered { result: Box::new(r), key: "other/fk/result".into() };
        let f = judge(&chain, &fk_case(&q), &q, &outcome, "arm_model/fk/result", &Tolerance::default());
        assert_eq!(f.iter().map(|f| f.problem).collect::<Vec<_>>(), [Problem::WrongNamespace]);
    }
}
