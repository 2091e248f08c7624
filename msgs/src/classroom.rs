//! The keys of a classroom (`braco classroom init`): every student's robots under
//! `lab/<student>`, the teacher's own space `lab/teacher`, `lab/shared` that everyone reads,
//! and the one emergency stop `lab/estop` that every arm obeys. The router's access rules
//! are written on these patterns.
//!
//! ```
//! use braco_msgs::{classroom, Namespace};
//! let alice = classroom::student("alice").unwrap();
//! assert_eq!(alice.everything(), "lab/alice/**");
//! assert_eq!(classroom::estop(), "lab/estop");
//! assert_eq!(classroom::grading_goals(), ["lab/*/**/fk/goal", "lab/*/**/ik/goal", "lab/*/**/velocity/goal"]);
//! assert_eq!(classroom::grading_queries(), ["lab/*/**/jacobian/compute"]);
//! ```

use crate::{name::join, topics, NameError, Namespace};

/// The first chunk of every classroom key.
pub const LAB: &str = "lab";

/// `lab`: the whole classroom.
pub fn lab() -> Namespace {
    Namespace::known(LAB)
}

/// `lab/<name>`: a student's space. A name that is not one key chunk is refused.
pub fn student(name: &str) -> Result<Namespace, NameError> {
    if name.contains('/') {
        return Err(NameError { name: name.to_string(), reason: "a student's name is one chunk (no `/`)" });
    }
    lab().child(name)
}

/// `lab/teacher`: the teacher's own space (the teacher's logger, notes).
pub fn teacher() -> Namespace {
    Namespace::known(&join(LAB, "teacher"))
}

/// `lab/shared`: what the teacher writes and everyone reads.
pub fn shared() -> Namespace {
    Namespace::known(&join(LAB, "shared"))
}

/// `lab/estop`: the classroom's emergency stop (the teacher's), which every arm under `lab`
/// obeys (see [`topics::estop_keys`]).
pub fn estop() -> String {
    topics::ESTOP.key(&lab())
}

/// The goal keys of every student's FK, IK and Jacobian nodes, `lab/*/**/fk/goal`,
/// `lab/*/**/ik/goal` and `lab/*/**/velocity/goal`: what `braco grade --class` may send.
pub fn grading_goals() -> [String; 3] {
    let every_student = join(LAB, "*");
    [topics::FK_GOAL.name(), topics::IK_GOAL.name(), topics::VELOCITY_GOAL.name()].map(|goal| join(&join(&every_student, "**"), goal))
}

/// The services of every student's Jacobian node, `lab/*/**/jacobian/compute`: what `braco
/// grade jacobian --class` may query.
pub fn grading_queries() -> [String; 1] {
    [join(&join(&join(LAB, "*"), "**"), crate::services::JACOBIAN_COMPUTE.name())]
}
