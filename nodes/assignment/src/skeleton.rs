//! `braco new node NAME --kind fk|ik`: a small runnable project with one function to write.
//!
//! - Python: `braco_node.py` (the contract, on eclipse-zenoh only), `braco_msgs.py` (braco's
//!   codec, standard library only), `robot.json` (joints, limits, controllers), and
//!   `fk_node.py` or `ik_node.py` with the student's function;
//! - Rust: a crate on [`crate::student`], `src/main.rs` with the student's function.
//!
//! Both come with a README that says what to write, how to run it and how to grade it, and
//! names the robot's joints and limits.

use std::path::{Path, PathBuf};

use crate::Kind;

/// The language of the project.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lang {
    Python,
    Rust,
}

/// One joint as the skeleton cites it.
#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    /// rad or m.
    pub lower: f64,
    /// rad or m.
    pub upper: f64,
    /// rad/s or m/s, the URDF's velocity limit (+∞ where it gives none).
    pub velocity: f64,
    /// Its position controller (`P/<controller>/command`).
    pub controller: String,
}

/// What to write.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The project's name: its folder, and the crate's name.
    pub name: String,
    pub kind: Kind,
    pub lang: Lang,
    /// The robot as the user named it (a built-in name, or a path).
    pub robot: String,
    /// The robot as the node loads it: a built-in name, or an absolute path.
    pub robot_path: String,
    /// The robot's namespace.
    pub namespace: String,
    pub root: String,
    pub tip: String,
    pub joints: Vec<Joint>,
    /// braco's source folder (the Rust crate depends on its `nodes/assignment`).
    pub braco: Option<PathBuf>,
    /// The manipulability below which a Jacobian node stops ([`crate::jacobian::floor`]).
    pub min_manipulability: f64,
}

impl Spec {
    /// The function the student writes.
    pub fn function(&self) -> &'static str {
        match self.kind {
            Kind::Fk => "forward_kinematics",
            Kind::Ik => "inverse_kinematics",
            Kind::Jacobian => "jacobian",
            Kind::Trajectory => "cubic",
            Kind::Planning => "plan",
        }
    }

    /// The file it is in, relative to the project.
    pub fn file(&self) -> &'static str {
        match (self.kind, self.lang) {
            (Kind::Fk, Lang::Python) => "fk_node.py",
            (Kind::Ik, Lang::Python) => "ik_node.py",
            (Kind::Jacobian, Lang::Python) => "jacobian_node.py",
            (Kind::Trajectory, Lang::Python) => "trajectory_node.py",
            (Kind::Planning, Lang::Python) => "planner_node.py",
            (_, Lang::Rust) => "src/main.rs",
        }
    }
}

/// Why the project was not written.
#[derive(Debug, thiserror::Error)]
pub enum SkeletonError {
    #[error("`{0}` is not a project name: use letters, digits and `_` (it becomes a folder and a crate)")]
    BadName(String),
    #[error("{0} already exists and is not empty: pick another name or folder")]
    Exists(PathBuf),
    #[error("a Rust node needs braco's source folder (it depends on braco-assignment): give it with --braco PATH")]
    NoBracoSource,
    #[error("cannot write {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
}

const PY_HARNESS: &str = include_str!("../templates/python/braco_node.py");
const PY_FK: &str = include_str!("../templates/python/fk_node.py");
const PY_IK: &str = include_str!("../templates/python/ik_node.py");
const PY_JACOBIAN: &str = include_str!("../templates/python/jacobian_node.py");
const PY_TRAJECTORY: &str = include_str!("../templates/python/trajectory_node.py");
const PY_README_TRAJECTORY: &str = include_str!("../templates/python/README_trajectory.md");
const PY_PLANNER: &str = include_str!("../templates/python/planner_node.py");
const PY_README_PLANNER: &str = include_str!("../templates/python/README_planner.md");
const PY_README: &str = include_str!("../templates/python/README.md");
const PY_README_JACOBIAN: &str = include_str!("../templates/python/README_jacobian.md");
const PY_CODEC: &str = include_str!("../../../msgs/python/braco_msgs.py");
const RS_CARGO: &str = include_str!("../templates/rust/Cargo.toml");
const RS_FK: &str = include_str!("../templates/rust/main_fk.rs");
const RS_IK: &str = include_str!("../templates/rust/main_ik.rs");
const RS_JACOBIAN: &str = include_str!("../templates/rust/main_jacobian.rs");
const RS_TRAJECTORY: &str = include_str!("../templates/rust/main_trajectory.rs");
const RS_README_TRAJECTORY: &str = include_str!("../templates/rust/README_trajectory.md");
const RS_PLANNER: &str = include_str!("../templates/rust/main_planner.rs");
const RS_README_PLANNER: &str = include_str!("../templates/rust/README_planner.md");
const RS_README: &str = include_str!("../templates/rust/README.md");
const RS_README_JACOBIAN: &str = include_str!("../templates/rust/README_jacobian.md");

/// Writes the project into `dir` (created; it must not hold anything yet). Returns the
/// files written.
pub fn write(dir: &Path, spec: &Spec) -> Result<Vec<PathBuf>, SkeletonError> {
    if spec.name.is_empty()
        || !spec.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || spec.name.starts_with(|c: char| c.is_ascii_digit())
    {
        return Err(SkeletonError::BadName(spec.name.clone()));
    }
    if dir.read_dir().is_ok_and(|mut d| d.next().is_some()) {
        return Err(SkeletonError::Exists(dir.to_path_buf()));
    }
    let fill = |t: &str| fill(t, spec);
    let files: Vec<(&str, String)> = match spec.lang {
        Lang::Python => vec![
            (
                spec.file(),
                fill(match spec.kind {
                    Kind::Fk => PY_FK,
                    Kind::Ik => PY_IK,
                    Kind::Jacobian => PY_JACOBIAN,
                    Kind::Trajectory => PY_TRAJECTORY,
                    Kind::Planning => PY_PLANNER,
                }),
            ),
            ("braco_node.py", PY_HARNESS.to_string()),
            ("braco_msgs.py", PY_CODEC.to_string()),
            ("robot.json", robot_json(spec)),
            (
                "README.md",
                fill(match spec.kind {
                    Kind::Jacobian => PY_README_JACOBIAN,
                    Kind::Trajectory => PY_README_TRAJECTORY,
                    Kind::Planning => PY_README_PLANNER,
                    Kind::Fk | Kind::Ik => PY_README,
                }),
            ),
        ],
        Lang::Rust => {
            let braco = spec.braco.as_ref().ok_or(SkeletonError::NoBracoSource)?;
            vec![
                ("Cargo.toml", fill(RS_CARGO).replace("{{BRACO}}", &braco.display().to_string())),
                (
                    spec.file(),
                    fill(match spec.kind {
                        Kind::Fk => RS_FK,
                        Kind::Ik => RS_IK,
                        Kind::Jacobian => RS_JACOBIAN,
                        Kind::Trajectory => RS_TRAJECTORY,
                        Kind::Planning => RS_PLANNER,
                    }),
                ),
                (
                    "README.md",
                    fill(match spec.kind {
                        Kind::Jacobian => RS_README_JACOBIAN,
                        Kind::Trajectory => RS_README_TRAJECTORY,
                        Kind::Planning => RS_README_PLANNER,
                        Kind::Fk | Kind::Ik => RS_README,
                    }),
                ),
            ]
        }
    };
    let mut written = Vec::new();
    for (name, text) in files {
        let path = dir.join(name);
        let io = |source| SkeletonError::Io { path: path.clone(), source };
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        std::fs::write(&path, text).map_err(io)?;
        written.push(path);
    }
    Ok(written)
}

fn robot_json(spec: &Spec) -> String {
    let joints: Vec<serde_json::Value> = spec
        .joints
        .iter()
        .map(|j| serde_json::json!({ "name": j.name, "lower": j.lower, "upper": j.upper, "velocity": j.velocity.is_finite().then_some(j.velocity), "controller": j.controller }))
        .collect();
    let v = serde_json::json!({
        "robot": spec.robot, "namespace": spec.namespace, "root": spec.root, "tip": spec.tip, "kind": spec.kind.as_str(), "joints": joints,
        "min_manipulability": spec.min_manipulability,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

fn fill(template: &str, spec: &Spec) -> String {
    let width = spec.joints.iter().map(|j| j.name.len()).max().unwrap_or(0);
    let comments = |prefix: &str| {
        spec.joints
            .iter()
            .enumerate()
            .map(|(i, j)| format!("{prefix}   q[{i}] {:<width$}  [{:+.4}, {:+.4}]", j.name, j.lower, j.upper))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let table = spec
        .joints
        .iter()
        .map(|j| format!("| `{}` | {:.4} | {:.4} | `{}` |", j.name, j.lower, j.upper, j.controller))
        .collect::<Vec<_>>()
        .join("\n");
    let controllers = spec.joints.iter().map(|j| format!("{:?}", j.controller)).collect::<Vec<_>>().join(", ");
    let names = spec.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>().join(", ");
    let (kind_words, example) = match spec.kind {
        Kind::Fk => {
            ("forward kinematics", format!("move_joints.py {} --namespace {}", vec!["0.3"; spec.joints.len()].join(" "), spec.namespace))
        }
        Kind::Ik => ("inverse kinematics", format!("move_to.py X Y Z --namespace {}", spec.namespace)),
        Kind::Jacobian => ("Jacobian and resolved-rate", format!("move_line.py 0.05 0 0 --namespace {}", spec.namespace)),
        Kind::Trajectory => ("trajectory", format!("follow_trajectory.py --namespace {}", spec.namespace)),
        Kind::Planning => ("planning", format!("plan_around.py --namespace {}", spec.namespace)),
    };
    template
        .replace("{{NAME}}", &spec.name)
        .replace("{{ROBOT}}", &spec.robot)
        .replace("{{ROBOT_PATH}}", &spec.robot_path.replace('\\', "\\\\").replace('"', "\\\""))
        .replace("{{NS}}", &spec.namespace)
        .replace("{{KIND}}", spec.kind.as_str())
        .replace("{{KIND_WORDS}}", kind_words)
        .replace("{{EXAMPLE}}", &example)
        .replace("{{ROOT}}", &spec.root)
        .replace("{{TIP}}", &spec.tip)
        .replace("{{DOF}}", &spec.joints.len().to_string())
        .replace("{{Q_NAMES}}", &names)
        .replace("{{JOINT_COMMENTS}}", &comments("#"))
        .replace("{{JOINT_COMMENTS_RS}}", &comments("//"))
        .replace("{{JOINT_TABLE}}", &table)
        .replace("{{CONTROLLERS}}", &controllers)
        .replace("{{FUNCTION}}", spec.function())
        .replace("{{FILE}}", spec.file())
        .replace("{{MIN_MANIPULABILITY}}", &format!("{:.4e}", spec.min_manipulability))
}
