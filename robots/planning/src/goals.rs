//! A pose goal as joint goals: every IK branch that reaches it, confirmed by FK, with the ones
//! in collision passed over, nearest first.

use braco_kinematics::ik::{IkError, NumericalOptions, Solution, Solver, Target};

use crate::check::{Checker, Contact};

/// Why a pose goal has no free configuration.
#[derive(Debug, thiserror::Error)]
pub enum GoalError {
    /// No IK answer at all.
    #[error("no joint values reach the goal: {0}")]
    Ik(#[from] IkError),
    /// Every answer collides.
    #[error("every one of the {} ways to reach the goal collides: {}", .0.len(), .0.iter().map(|(b, c)| format!("{b}: {c}")).collect::<Vec<_>>().join("; "))]
    AllInCollision(Vec<(String, Contact)>),
}

/// The IK answers for `target` that are free in `checker`'s scene, nearest first to
/// `current` (by the motion the kinematics orders them with).
pub fn free_goals(checker: &Checker, target: &Target, current: &[f64]) -> Result<Vec<Solution>, GoalError> {
    let mut solver = Solver::for_chain(checker.model().chain());
    let answers = solver.solve_all(target, current, &NumericalOptions::default())?;
    let mut scratch = checker.scratch();
    let mut free = Vec::new();
    let mut hit = Vec::new();
    for (k, s) in answers.into_iter().enumerate() {
        match checker.contact(&s.q, &mut scratch) {
            None => free.push(s),
            Some(c) => hit.push((s.branch.map(str::to_string).unwrap_or_else(|| format!("answer {}", k + 1)), c)),
        }
    }
    if free.is_empty() {
        return Err(GoalError::AllInCollision(hit));
    }
    Ok(free)
}
