//! The grader's test cases: seeded, by category, from the chain alone (no network).
//!
//! The same chain, count and seed give the same cases (rand's `StdRng`, seeded).

use braco_kinematics::{ik, Chain, ChainJointKind};
use nalgebra::Vector3;
use rand::{rngs::StdRng, Rng, SeedableRng};
use serde::Serialize;

use crate::Kind;

/// What a case tests; the report counts by category.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    /// Every joint at 0 (the pose the DH table is written in).
    Zero,
    /// Joints drawn uniformly inside their limits.
    Random,
    /// One joint at, or just inside, one of its limits.
    Limits,
    /// A singular pose: the elbow stretched, or the tip on the first joint's axis (aligned axes).
    Singular,
    /// IK: a target on the outer boundary of the workspace (the arm stretched).
    Boundary,
    /// IK: a target beyond the arm's reach; it must be refused.
    Unreachable,
    /// FK: a joint outside its limits; it must be refused.
    OutOfLimits,
    /// Jacobian: just off a singular pose (the manipulability small, the Jacobian defined).
    NearSingular,
    /// Jacobian: a straight line at a speed, by resolved rate on the simulated arm.
    Line,
    /// Jacobian: a line that runs the arm out to its stretched pose; the node must stop before
    /// it, saying why.
    IntoSingularity,
    /// Trajectory: a cubic per segment, at given times.
    Cubic,
    /// Trajectory: a quintic per segment, at given times.
    Quintic,
    /// Trajectory: a trapezoidal velocity per segment, as fast as the limits allow.
    Trapezoidal,
    /// Planning: nothing between the start and the goal.
    Free,
    /// Planning: a box on the straight motion's way.
    AroundBox,
}

impl Category {
    /// As the report prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            Category::Zero => "zero",
            Category::Random => "random",
            Category::Limits => "limits",
            Category::Singular => "singular",
            Category::Boundary => "boundary",
            Category::Unreachable => "unreachable",
            Category::OutOfLimits => "out_of_limits",
            Category::NearSingular => "near_singular",
            Category::Line => "line",
            Category::IntoSingularity => "into_singularity",
            Category::Cubic => "cubic",
            Category::Quintic => "quintic",
            Category::Trapezoidal => "trapezoidal",
            Category::Free => "free",
            Category::AroundBox => "around_box",
        }
    }

    /// Whether the node must refuse the goal.
    pub fn must_refuse(self) -> bool {
        matches!(self, Category::Unreachable | Category::OutOfLimits)
    }
}

/// What is sent.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
#[allow(clippy::large_enum_variant)] // a case is made once and judged once
pub enum Goal {
    /// FK: joint values, chain order (rad or m).
    Joints(Vec<f64>),
    /// IK: a tip position in the chain's root frame (m).
    Position([f64; 3]),
    /// Jacobian: the joint values (rad or m) to take it at, on `P/jacobian/compute`.
    Jacobian(Vec<f64>),
    /// Jacobian: from `start` (joints), the tip at `linear` (m/s, root frame) for `duration` s,
    /// on `P/velocity/goal`.
    Line { start: Vec<f64>, linear: [f64; 3], duration: f64 },
    /// Trajectory: the request, on `P/trajectory/compute`.
    Trajectory(braco_msgs::TrajectoryGoal),
    /// Planning: from `start` to `goal` (joints), around `obstacle` if there is one, on
    /// `P/planner/plan`.
    Plan { start: Vec<f64>, goal: Vec<f64>, obstacle: Option<Obstacle> },
}

/// A planning case's obstacle: a box of side `size` (m) centred at `center` (m, root frame).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Obstacle {
    pub center: [f64; 3],
    pub size: f64,
}

/// One case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// `category-k`, unique in a run.
    pub id: String,
    pub category: Category,
    /// What the case is, in words (`base_to_00 at its upper limit`).
    pub description: String,
    pub goal: Goal,
}

/// `n` cases for `kind` (FK or IK; the other kinds' cases are made by their own modules:
/// `crate::jacobian`, `crate::trajectory`, `crate::planning`) with `seed`. Every category gets at least one case when `n` allows
/// (zero, limits, singular, …, then random); a category the chain cannot give (a singular
/// pose of an arm that has none within its limits) gives its share to random.
pub fn generate(chain: &Chain, kind: Kind, n: usize, seed: u64) -> Vec<Case> {
    let mut rng = StdRng::seed_from_u64(seed);
    let shares: &[(Category, f64)] = match kind {
        Kind::Fk => &[(Category::Zero, 0.0), (Category::Limits, 0.2), (Category::Singular, 0.15), (Category::OutOfLimits, 0.1)],
        Kind::Ik => &[
            (Category::Zero, 0.0),
            (Category::Limits, 0.15),
            (Category::Singular, 0.1),
            (Category::Boundary, 0.1),
            (Category::Unreachable, 0.1),
        ],
        Kind::Jacobian | Kind::Trajectory | Kind::Planning => &[],
    };
    let mut cases = Vec::with_capacity(n);
    for &(category, share) in shares {
        let count = ((n as f64 * share).round() as usize).max(1).min(n.saturating_sub(cases.len()));
        for _ in 0..count {
            let k = cases.iter().filter(|c: &&Case| c.category == category).count();
            if let Some((description, goal)) = make(chain, kind, category, &mut rng) {
                cases.push(Case { id: format!("{}-{}", category.as_str(), k + 1), category, description, goal });
            }
        }
    }
    let mut k = 0;
    while cases.len() < n {
        let (description, goal) = make(chain, kind, Category::Random, &mut rng).expect("random poses always exist");
        k += 1;
        cases.push(Case { id: format!("random-{k}"), category: Category::Random, description, goal });
    }
    cases
}

/// One case of a category, or None when the chain has none.
fn make(chain: &Chain, kind: Kind, category: Category, rng: &mut StdRng) -> Option<(String, Goal)> {
    let names = chain.joint_names();
    let (description, q) = match category {
        Category::Zero => ("every joint at 0".to_string(), chain.joints().iter().map(|j| 0f64.clamp(j.lower, j.upper)).collect()),
        Category::Random => ("joints drawn inside their limits".to_string(), random_q(chain, rng)),
        Category::Limits => {
            let mut q = random_q(chain, rng);
            let limited: Vec<usize> = (0..chain.dof()).filter(|&i| bounded(chain, i)).collect();
            let i = *limited.get(rng.random_range(0..limited.len().max(1)))?;
            let j = &chain.joints()[i];
            let (at, side) = if rng.random_bool(0.5) { (j.upper, "upper") } else { (j.lower, "lower") };
            let inside = if rng.random_bool(0.5) { 0.0 } else { 0.01 };
            q[i] = if side == "upper" { at - inside } else { at + inside };
            let how = if inside == 0.0 { "at" } else { "0.01 inside" };
            (format!("{} {how} its {side} limit", names[i]), q)
        }
        // The workspace's boundary is the arm stretched; a singular pose is that, or the tip
        // on the first joint's axis.
        Category::Boundary => stretched(chain, rng)?,
        Category::Singular if rng.random_bool(0.5) => stretched(chain, rng).or_else(|| on_first_axis(chain, rng))?,
        Category::Singular => on_first_axis(chain, rng).or_else(|| stretched(chain, rng))?,
        // The Jacobian's own categories (`crate::jacobian`).
        Category::NearSingular
        | Category::Line
        | Category::IntoSingularity
        | Category::Cubic
        | Category::Quintic
        | Category::Trapezoidal
        | Category::Free
        | Category::AroundBox => return None,
        Category::Unreachable => {
            let reach = reach(chain);
            let dir = loop {
                let v = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(0.0..1.0));
                if v.norm() > 0.2 && v.norm() <= 1.0 {
                    break v.normalize();
                }
            };
            let p = reach.0 + dir * reach.1 * rng.random_range(1.1..1.6);
            let p = [p.x, p.y, p.z];
            // Kept only if braco's own IK finds nothing there either.
            let refused = braco_motion::solve(chain, &braco_msgs::PoseGoal { position: p, ..Default::default() }, &chain.mid_limits());
            if refused.status != braco_msgs::MotionStatus::Rejected {
                return None;
            }
            return Some((
                format!("{:.2} m from the shoulder, the reach is {:.2} m", (Vector3::from(p) - reach.0).norm(), reach.1),
                Goal::Position(p),
            ));
        }
        Category::OutOfLimits => {
            let mut q = random_q(chain, rng);
            let limited: Vec<usize> = (0..chain.dof()).filter(|&i| bounded(chain, i)).collect();
            let i = *limited.get(rng.random_range(0..limited.len().max(1)))?;
            let j = &chain.joints()[i];
            let beyond = rng.random_range(0.05..0.5);
            let (v, side) =
                if rng.random_bool(0.5) { (j.upper + beyond, "above its upper") } else { (j.lower - beyond, "below its lower") };
            q[i] = v;
            (format!("{} = {v:.3}, {beyond:.3} {side} limit", names[i]), q)
        }
    };
    Some(match kind {
        Kind::Fk => (description, Goal::Joints(q)),
        Kind::Jacobian | Kind::Trajectory | Kind::Planning => (description, Goal::Jacobian(q)),
        Kind::Ik => {
            let p = chain.fk_unchecked(&q).translation.vector;
            (format!("the tip where {description} puts it"), Goal::Position([p.x, p.y, p.z]))
        }
    })
}

fn bounded(chain: &Chain, i: usize) -> bool {
    let j = &chain.joints()[i];
    !j.continuous && j.lower.is_finite() && j.upper.is_finite()
}

/// Uniform inside the limits, 5 % in from each end (continuous joints: [−π, π]).
pub(crate) fn random_q(chain: &Chain, rng: &mut StdRng) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) =
                if j.lower.is_finite() && j.upper.is_finite() { (j.lower, j.upper) } else { (-std::f64::consts::PI, std::f64::consts::PI) };
            let m = 0.05 * (hi - lo);
            rng.random_range(lo + m..=hi - m)
        })
        .collect()
}

/// The position Jacobian's manipulability, relative to the largest of many random poses.
fn singular(chain: &Chain, q: &[f64], typical: f64) -> bool {
    chain.manipulability(q).is_ok_and(|m| m <= 1e-6 * typical)
}

pub(crate) fn typical_manipulability(chain: &Chain) -> f64 {
    let mut rng = StdRng::seed_from_u64(0);
    (0..64).map(|_| chain.manipulability(&random_q(chain, &mut rng)).unwrap_or(0.0)).fold(0.0, f64::max)
}

/// A stretched (or folded) elbow: a joint after the first at 0 that makes the pose singular.
pub(crate) fn stretched(chain: &Chain, rng: &mut StdRng) -> Option<(String, Vec<f64>)> {
    let typical = typical_manipulability(chain);
    let names = chain.joint_names();
    for _ in 0..16 {
        let mut q = random_q(chain, rng);
        let candidates: Vec<usize> = (1..chain.dof())
            .filter(|&i| {
                chain.joints()[i].kind == ChainJointKind::Revolute && chain.joints()[i].lower <= 0.0 && chain.joints()[i].upper >= 0.0
            })
            .collect();
        if candidates.is_empty() {
            return None;
        }
        let i = candidates[rng.random_range(0..candidates.len())];
        q[i] = 0.0;
        if singular(chain, &q, typical) {
            return Some((format!("{} at 0: the arm stretched", names[i]), q));
        }
    }
    None
}

/// The tip on the first joint's axis (the first and last axes aligned): the first joint's
/// angle is free. Found by bisection on the second joint.
fn on_first_axis(chain: &Chain, rng: &mut StdRng) -> Option<(String, Vec<f64>)> {
    if chain.dof() < 2 || chain.joints()[0].kind != ChainJointKind::Revolute {
        return None;
    }
    let first = &chain.joints()[0];
    let axis_point = first.origin.translation.vector;
    let axis = first.origin.rotation * first.axis;
    let radial = |q: &[f64]| {
        let p = chain.fk_unchecked(q).translation.vector - axis_point;
        p - axis * axis.dot(&p)
    };
    let j1 = &chain.joints()[1];
    for _ in 0..16 {
        let mut q = random_q(chain, rng);
        let (lo, hi) = (j1.lower.max(-std::f64::consts::PI), j1.upper.min(std::f64::consts::PI));
        let steps = 64;
        // Signed: which side of the axis, against the side the scan starts on.
        q[1] = lo;
        let reference = radial(&q);
        let off_axis = |q: &[f64]| {
            let r = radial(q);
            r.norm() * r.dot(&reference).signum()
        };
        let at = |v: f64, q: &mut Vec<f64>| {
            q[1] = v;
            off_axis(q)
        };
        let mut prev = (lo, at(lo, &mut q));
        for k in 1..=steps {
            let v = lo + (hi - lo) * k as f64 / steps as f64;
            let f = at(v, &mut q);
            if f.signum() != prev.1.signum() {
                let (mut a, mut b) = (prev.0, v);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if at(m, &mut q).signum() == at(a, &mut q).signum() {
                        a = m
                    } else {
                        b = m
                    }
                }
                q[1] = 0.5 * (a + b);
                if radial(&q).norm() < 1e-9 && chain.within_limits(&q, 0.0) {
                    return Some((format!("the tip on {}'s axis", first.name), q));
                }
                break;
            }
            prev = (v, f);
        }
    }
    None
}

/// The shoulder (the first joint's origin) and the farthest the tip gets from it.
pub(crate) fn reach(chain: &Chain) -> (Vector3<f64>, f64) {
    // Where the second joint sits (at zero; its origin is fixed while the first turns about
    // an axis through it for the arms this targets).
    let shoulder = match chain.joints() {
        [first, second, ..] => (first.origin * second.origin).translation.vector,
        [first] => first.origin.translation.vector,
        [] => Vector3::zeros(),
    };
    let mut rng = StdRng::seed_from_u64(1);
    let far = (0..2000).map(|_| (chain.fk_unchecked(&random_q(chain, &mut rng)).translation.vector - shoulder).norm()).fold(0.0, f64::max);
    (shoulder, far)
}

/// Every solution braco's IK finds for a position, nearest `current` first (the branches a
/// student's node is compared with).
pub fn braco_solutions(chain: &Chain, p: [f64; 3], current: &[f64]) -> Vec<ik::Solution> {
    let target = ik::Target { position: Vector3::from(p), orientation: None };
    ik::Solver::for_chain(chain).solve_all(&target, current, &ik::NumericalOptions::default()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm() -> Chain {
        Chain::new(&braco_robot::Robot::load("arm_model").unwrap(), None).unwrap()
    }

    #[test]
    fn the_same_seed_gives_the_same_cases_and_every_category_gets_one() {
        let chain = arm();
        let a = generate(&chain, Kind::Ik, 12, 5);
        assert_eq!(a, generate(&chain, Kind::Ik, 12, 5));
        assert_ne!(a, generate(&chain, Kind::Ik, 12, 6));
        assert_eq!(a.len(), 12);
        for c in [Category::Zero, Category::Random, Category::Limits, Category::Singular, Category::Boundary, Category::Unreachable] {
            assert!(a.iter().any(|x| x.category == c), "no {c:?} case in {a:#?}");
        }
    }

    #[test]
    fn fk_cases_are_inside_the_limits_except_the_out_of_limit_ones() {
        let chain = arm();
        for c in generate(&chain, Kind::Fk, 40, 2) {
            let Goal::Joints(q) = &c.goal else { panic!("an FK case with a position") };
            assert_eq!(chain.within_limits(q, 0.0), c.category != Category::OutOfLimits, "{c:?}");
        }
    }

    #[test]
    fn singular_and_boundary_targets_are_singular_and_unreachable_ones_are_out_of_reach() {
        let chain = arm();
        let typical = typical_manipulability(&chain);
        let mut rng = StdRng::seed_from_u64(9);
        let (_, q) = stretched(&chain, &mut rng).unwrap();
        assert!(singular(&chain, &q, typical));
        let (_, q) = on_first_axis(&chain, &mut rng).unwrap();
        let p = chain.fk_unchecked(&q).translation.vector;
        assert!(p.x.hypot(p.y) < 1e-6, "{p}");
        for c in generate(&chain, Kind::Ik, 30, 4).iter().filter(|c| c.category == Category::Unreachable) {
            let Goal::Position(p) = c.goal else { panic!() };
            assert!(braco_solutions(&chain, p, &chain.mid_limits()).is_empty(), "{c:?}");
        }
    }
}
