//! `braco new node NAME --kind fk|ik`: the skeleton of a student's FK or IK node.

use std::path::PathBuf;

use braco_assignment::{
    skeleton::{self, Joint, Lang, Spec},
    Kind,
};
use braco_control::config::ControllerConfig;
use braco_kinematics::Chain;
use braco_robot::Robot;

#[derive(clap::Subcommand)]
pub(super) enum NewCommand {
    /// A node of your own (the course's FK or IK node): a runnable project with one function to write.
    ///
    /// Example: `braco new node my_fk --kind fk` then `python my_fk/fk_node.py`
    Node(NodeArgs),
}

#[derive(clap::Args)]
pub(super) struct NodeArgs {
    /// The project's name (and folder): letters, digits and `_`.
    pub name: String,
    /// `fk` (angles in, pose out), `ik` (a position in, every solution out) or `jacobian`
    /// (the Jacobian at any joints, and a straight line at a speed by resolved rate).
    #[arg(long)]
    pub kind: Kind,
    /// A built-in robot or a .urdf/.xacro file.
    #[arg(long, default_value = "arm_model")]
    pub robot: String,
    /// `python` (eclipse-zenoh only) or `rust` (a crate on braco-assignment).
    #[arg(long, default_value = "python", value_parser = ["python", "rust"])]
    pub lang: String,
    /// The folder to create the project in.
    #[arg(long, default_value = ".")]
    pub dir: PathBuf,
    /// The robot's namespace (default: its name).
    #[arg(long)]
    pub namespace: Option<String>,
    /// A ROS controller YAML naming each joint's position controller (default: the robot's
    /// built-in controllers).
    #[arg(long)]
    pub controllers: Option<PathBuf>,
    /// braco's source folder, which a Rust node depends on (default: the one this braco was
    /// built from).
    #[arg(long)]
    pub braco: Option<PathBuf>,
}

pub(super) fn run(command: NewCommand) -> anyhow::Result<()> {
    let NewCommand::Node(a) = command;
    let robot = Robot::load(&a.robot)?;
    let chain = Chain::new(&robot, None)?;
    let controllers = match &a.controllers {
        Some(f) => Some(ControllerConfig::from_file(f)?),
        None => super::controllers::builtin_controllers(&robot.name)?,
    };
    let names = super::controllers::motion_controllers(&chain, controllers.as_ref()).ok_or_else(|| {
        anyhow::anyhow!(
            "robot `{}` has no position controller for each of its joints ({}); give a controller file with --controllers",
            robot.name,
            chain.joint_names().join(", ")
        )
    })?;
    let joints = chain
        .joints()
        .iter()
        .zip(names)
        .map(|(j, controller)| Joint { name: j.name.clone(), lower: j.lower, upper: j.upper, velocity: j.velocity, controller })
        .collect();
    // A file is named by its absolute path, so that the node finds it from its own folder.
    let robot_path = match std::path::Path::new(&a.robot) {
        p if p.is_file() => p.canonicalize()?.display().to_string(),
        _ => a.robot.clone(),
    };
    let braco = a.braco.clone().or_else(|| {
        let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        here.join("nodes/assignment/Cargo.toml").is_file().then_some(here)
    });
    let lang = if a.lang == "rust" { Lang::Rust } else { Lang::Python };
    let spec = Spec {
        name: a.name.clone(),
        kind: a.kind,
        lang,
        robot: a.robot.clone(),
        robot_path,
        namespace: a.namespace.clone().unwrap_or_else(|| robot.name.clone()),
        root: chain.root_name().to_string(),
        tip: chain.tip_name().to_string(),
        joints,
        braco: braco.map(|b| b.canonicalize().unwrap_or(b)),
        min_manipulability: braco_assignment::jacobian::floor(&chain),
    };
    let dir = a.dir.join(&a.name);
    let files = skeleton::write(&dir, &spec)?;
    println!("wrote {} ({} node of {}, {}):", dir.display(), a.kind.as_str(), a.robot, a.lang);
    for f in &files {
        println!("  {}", f.display());
    }
    let file = dir.join(spec.file());
    let run = match lang {
        Lang::Python => format!("python {}", file.display()),
        Lang::Rust => format!("{}/target/debug/{}", dir.display(), a.name),
    };
    let function = spec.function();
    println!("\nnext: write {function} in {}, then", file.display());
    if lang == Lang::Rust {
        println!("  cargo build --manifest-path {}/Cargo.toml   # the first build takes a few minutes", dir.display());
    }
    match a.kind {
        Kind::Jacobian => println!("  braco launch                         # the arm (its kinematics node stays)"),
        // A trajectory node computes; the grader's own arm carries its answers out.
        Kind::Trajectory => {}
        Kind::Planning => println!("  braco launch                         # the arm (its kinematics node checks collisions for you)"),
        Kind::Fk | Kind::Ik => println!("  braco launch --without kinematics    # the arm, for your node"),
    }
    println!("  {run}");
    println!("  braco grade {} --robot {} -- {run}   # check it", a.kind.as_str(), a.robot);
    Ok(())
}
