//! The course's assignment (the paper's project): students write the FK and IK nodes, braco
//! grades them.
//!
//! - [`skeleton`]: `braco new node NAME --kind fk|ik` writes a runnable project (Python on
//!   eclipse-zenoh, or a Rust crate on [`student`]) that already speaks the contract and leaves
//!   one function to write;
//! - [`student`]: what a Rust student node runs on: braco's motion-goal handling
//!   (`braco-kinematics-nodes`) around the student's function;
//! - [`cases`]: seeded test cases by category (random, limits, zero, singular, workspace
//!   boundary, unreachable, out of limits), plain Rust, no network;
//! - [`judge`]: one answer judged against braco's kinematics, with what went wrong in words a
//!   student understands (a sign on one joint, degrees for radians, a missing branch);
//! - [`report`]: the table by category, the score, JUnit XML and JSON;
//! - [`grader`]: the cases sent over Zenoh to the node under test, one at a time, each with
//!   its own timeout.
//!
//! - [`jacobian`]: the Jacobian assignment's cases and judges (the Jacobian column by
//!   column, the line the arm followed by resolved rate, the stop before a singularity);
//! - [`trajectory`]: the trajectory assignment's cases and judges (the samples' continuity,
//!   via points, limits, duration against the time-optimal one, and the arm's tracking);
//! - [`planning`]: the planning assignment's cases and judge (a student's path checked on the
//!   exact geometry, beside braco's own plan);
//! - [`pid`]: the PID lab (a student's gains, judged on the step responses);
//! - [`class`]: a class's history of runs, and the page of what it learned.
//!
//! The contract a graded node keeps is in ARCHITECTURE.md ("The assignment").

pub mod cases;
pub mod class;
pub mod grader;
pub mod jacobian;
pub mod judge;
pub mod pid;
pub mod planning;
pub mod report;
pub mod skeleton;
pub mod student;
pub mod student_jacobian;
pub mod student_planner;
pub mod student_trajectory;
pub mod trajectory;

/// Which node is graded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Forward kinematics: `P/fk/goal` → `P/fk/result`.
    Fk,
    /// Inverse kinematics: `P/ik/goal` → `P/ik/result`.
    Ik,
    /// The Jacobian and resolved rate: `P/jacobian/compute`, and `P/velocity/goal` →
    /// `P/velocity/result`.
    Jacobian,
    /// Trajectories through via points: `P/trajectory/compute`.
    Trajectory,
    /// A planner around obstacles: `P/planner/plan`.
    Planning,
}

impl Kind {
    /// `fk` or `ik`, as in the keys.
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Fk => "fk",
            Kind::Ik => "ik",
            Kind::Jacobian => "jacobian",
            Kind::Trajectory => "trajectory",
            Kind::Planning => "planning",
        }
    }

    /// The full key of the goals this kind of node takes in `ns`.
    pub fn goal_key(self, ns: &braco_msgs::Namespace) -> String {
        match self {
            Kind::Fk => braco_msgs::topics::FK_GOAL.key(ns),
            Kind::Ik => braco_msgs::topics::IK_GOAL.key(ns),
            Kind::Jacobian => braco_msgs::topics::VELOCITY_GOAL.key(ns),
            Kind::Trajectory => braco_msgs::services::TRAJECTORY_COMPUTE.key(ns),
            Kind::Planning => braco_msgs::services::PLANNER_PLAN.key(ns),
        }
    }

    /// The topic of its results.
    pub fn result_topic(self) -> braco_msgs::Topic<braco_msgs::MotionResult> {
        match self {
            Kind::Fk => braco_msgs::topics::FK_RESULT,
            Kind::Ik => braco_msgs::topics::IK_RESULT,
            // (Its answers are the service's replies; a trajectory controller's results come here.)
            Kind::Jacobian | Kind::Trajectory | Kind::Planning => braco_msgs::topics::VELOCITY_RESULT,
        }
    }
}
