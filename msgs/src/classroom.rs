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
//! assert_eq!(
//!     classroom::grading_goals(),
//!     ["lab/*/**/fk/goal", "lab/*/**/ik/goal", "lab/*/**/velocity/goal", "lab/*/**/arm_controller/command"]
//! );
//! assert_eq!(
//!     classroom::grading_queries(),
//!     [
//!         "lab/*/**/jacobian/compute",
//!         "lab/*/**/trajectory/compute",
//!         "lab/*/**/planner/plan",
//!         "lab/*/**/scene/add",
//!         "lab/*/**/scene/remove",
//!     ]
//! );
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

/// The trajectory controller through which `braco grade trajectory --class` carries a
/// student's trajectories out: `arm_controller`, the name of the JointTrajectoryController in
/// braco's `config/arm_model_trajectory.yaml` and in MoveIt's generated configurations. The
/// rules let the teacher command that controller of every student, and no other.
pub const GRADED_TRAJECTORY_CONTROLLER: &str = "arm_controller";

/// `lab/*/**/<suffix>`: `suffix` under every robot of every student.
fn every_student(suffix: &str) -> String {
    join(&join(&join(LAB, "*"), "**"), suffix)
}

/// What `braco grade --class` may send to every student: the goals of their FK, IK and
/// Jacobian nodes (`lab/*/**/fk/goal`, `…/ik/goal`, `…/velocity/goal`), and the command of
/// their [`GRADED_TRAJECTORY_CONTROLLER`] (`lab/*/**/arm_controller/command`), which carries
/// the trajectories of their trajectory node out.
pub fn grading_goals() -> [String; 4] {
    // A constant of one chunk: always a valid controller name.
    let trajectory = topics::trajectory_command(GRADED_TRAJECTORY_CONTROLLER).expect("a valid controller name");
    [topics::FK_GOAL.name(), topics::IK_GOAL.name(), topics::VELOCITY_GOAL.name(), trajectory.name()].map(every_student)
}

/// What `braco grade --class` may query of every student: their Jacobian, trajectory and
/// planning nodes (`…/jacobian/compute`, `…/trajectory/compute`, `…/planner/plan`), and the
/// scene of their kinematics node (`…/scene/add`, `…/scene/remove`: each planning case's
/// obstacle, which their planner checks against).
pub fn grading_queries() -> [String; 5] {
    use crate::services::*;
    [JACOBIAN_COMPUTE.name(), TRAJECTORY_COMPUTE.name(), PLANNER_PLAN.name(), SCENE_ADD.name(), SCENE_REMOVE.name()].map(every_student)
}
