//! What a student's Rust FK or IK node runs on: braco's own goal handling
//! ([`braco_motion`]) with the student's function in place of braco's
//! kinematics, so the node keeps the contract the grader checks.
//!
//! ```no_run
//! use braco_assignment::student::{serve_fk, Assignment, Matrix4};
//!
//! fn forward_kinematics(q: &[f64]) -> Result<Matrix4<f64>, String> {
//!     Err("not implemented yet".into())
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     let a = Assignment { robot: "arm_model", namespace: "arm_model", controllers: &["j1", "j2", "j3"] };
//!     serve_fk(&a, forward_kinematics)
//! }
//! ```
//!
//! The namespace and the network come from the environment as for the Python skeleton:
//! `BRACO_NAMESPACE`, `BRACO_CONNECT` (comma-separated endpoints), `BRACO_MODE`,
//! `BRACO_NO_MULTICAST`, `BRACO_ZENOH_CONFIG`.

use std::{process::ExitCode, sync::Arc};

use braco_kinematics::Chain;
use braco_motion::{self as motion, Kinematics, MotionConfig};
use braco_msgs::PoseGoal;
use braco_robot::Robot;
use braco_runtime::{Mode, Namespace, Node, NodeOptions, SessionConfig};
pub use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The robot a skeleton was written for.
#[derive(Debug, Clone)]
pub struct Assignment {
    /// A built-in robot or a .urdf/.xacro path.
    pub robot: &'static str,
    /// The namespace when `BRACO_NAMESPACE` is not set.
    pub namespace: &'static str,
    /// The position controller of each joint, root to tip.
    pub controllers: &'static [&'static str],
}

/// A student's forward kinematics: the tip pose for joint angles (rad, root to tip), as the
/// 4x4 homogeneous transform a DH derivation gives.
pub type ForwardFn = fn(&[f64]) -> Result<Matrix4<f64>, String>;
/// A student's inverse kinematics: every solution for a tip position (m).
pub type InverseFn = fn(&Vector3<f64>) -> Result<Vec<Vec<f64>>, String>;

/// Runs an FK node until Ctrl-C; the exit code says whether it could start.
pub fn serve_fk(a: &Assignment, forward: ForwardFn) -> ExitCode {
    serve(a, Student { forward: Some(forward), inverse: None }, "fk_node")
}

/// Runs an IK node until Ctrl-C; the exit code says whether it could start.
pub fn serve_ik(a: &Assignment, inverse: InverseFn) -> ExitCode {
    serve(a, Student { forward: None, inverse: Some(inverse) }, "ik_node")
}

struct Student {
    forward: Option<ForwardFn>,
    inverse: Option<InverseFn>,
}

/// The student's function, with a panic turned into an answer.
pub(crate) fn guarded<T>(name: &str, f: impl FnOnce() -> Result<T, String> + std::panic::UnwindSafe) -> Result<T, String> {
    std::panic::catch_unwind(f).unwrap_or_else(|p| {
        let what = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned()).unwrap_or_default();
        Err(format!("{name} panicked: {what}"))
    })
}

impl Kinematics for Student {
    fn forward(&self, q: &[f64]) -> Result<Isometry3<f64>, String> {
        let f = self.forward.ok_or("this is an IK node: it has no forward kinematics")?;
        let q = q.to_vec();
        let m = guarded("forward_kinematics", move || f(&q))?;
        if !m.iter().all(|v| v.is_finite()) {
            return Err(format!("forward_kinematics returned a matrix with NaN or infinity: {m}"));
        }
        Ok(isometry(&m))
    }

    fn inverse(&self, goal: &PoseGoal, current: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        let f = self.inverse.ok_or("this is an FK node: it has no inverse kinematics")?;
        if goal.orientation.is_some() {
            return Err("this node solves for a position only: leave `orientation` out".into());
        }
        let p = Vector3::from(goal.position);
        let mut s = guarded("inverse_kinematics", move || f(&p))?;
        if let Some((k, bad)) = s.iter().enumerate().find(|(_, q)| q.len() != current.len() || q.iter().any(|v| !v.is_finite())) {
            return Err(format!("inverse_kinematics: solution {k} = {bad:?} is not {} finite angles", current.len()));
        }
        let distance = |q: &Vec<f64>| q.iter().zip(current).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
        s.sort_by(|a, b| distance(a).total_cmp(&distance(b)));
        Ok(s)
    }
}

/// The rigid transform of a homogeneous matrix: its translation, and the rotation nearest its
/// upper-left 3x3 block (a slightly non-orthogonal product stays usable).
pub fn isometry(m: &Matrix4<f64>) -> Isometry3<f64> {
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&r));
    Isometry3::from_parts(Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), rotation)
}

fn serve(a: &Assignment, student: Student, name: &str) -> ExitCode {
    block_on(name, run(a, student, name))
}

/// Runs `node` (a student node's whole life) on a runtime of its own; the exit code says
/// whether it could start, and `name:` what went wrong.
pub(crate) fn block_on(name: &str, node: impl std::future::Future<Output = Result<(), String>>) -> ExitCode {
    let rt = match tokio::runtime::Builder::new_multi_thread().enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("{name}: cannot start: {e}");
            return ExitCode::FAILURE;
        }
    };
    match rt.block_on(node) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// A student node's robot, namespace (`BRACO_NAMESPACE`, else the skeleton's), session and
/// node `name`, from the environment braco's commands read.
pub(crate) async fn open(a: &Assignment, name: &str) -> Result<(Arc<Chain>, Namespace, zenoh::Session, Node), String> {
    let robot = Robot::load(a.robot).map_err(|e| e.to_string())?;
    let chain = Arc::new(Chain::new(&robot, None).map_err(|e| e.to_string())?);
    let ns = std::env::var("BRACO_NAMESPACE").ok().filter(|n| !n.is_empty()).unwrap_or_else(|| a.namespace.to_string());
    let ns = Namespace::new(&ns).map_err(|e| format!("namespace `{ns}`: {e}"))?;
    let session = session_config()?.open().await.map_err(|e| e.to_string())?;
    let node = Node::new(&session, &ns, name, NodeOptions::from_env().map_err(|e| e.to_string())?).await.map_err(|e| e.to_string())?;
    Ok((chain, ns, session, node))
}

/// The session from the same variables braco's commands read.
pub(crate) fn session_config() -> Result<SessionConfig, String> {
    let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let list = |k: &str| var(k).map(|v| v.split(',').map(str::to_string).collect()).unwrap_or_default();
    Ok(SessionConfig {
        config_file: var("BRACO_ZENOH_CONFIG").map(Into::into),
        mode: var("BRACO_MODE").map(|m| m.parse::<Mode>()).transpose().map_err(|e| format!("BRACO_MODE: {e}"))?,
        connect: list("BRACO_CONNECT"),
        listen: list("BRACO_LISTEN"),
        no_multicast: var("BRACO_NO_MULTICAST").is_some_and(|v| v != "false" && v != "0"),
    })
}

async fn run(a: &Assignment, student: Student, name: &str) -> Result<(), String> {
    let shutdown = braco_runtime::shutdown_signal();
    let (chain, ns, session, node) = open(a, name).await?;
    let (fk_goals, ik_goals) = (student.forward.is_some(), student.inverse.is_some());
    let config =
        MotionConfig { controllers: a.controllers.iter().map(|c| c.to_string()).collect(), fk_goals, ik_goals, ..Default::default() };
    let task = motion::spawn(node, chain, Arc::new(student), config).await.map_err(|e| e.to_string())?;
    let kind = if fk_goals { crate::Kind::Fk } else { crate::Kind::Ik };
    println!("{} node ready: goals on {}, results on {}", kind.as_str(), kind.goal_key(&ns), kind.result_topic().key(&ns));
    shutdown.await;
    task.abort();
    braco_runtime::close(&session).await;
    Ok(())
}
