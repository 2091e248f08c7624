//! The command line: one module per verb.

mod bag;
mod classroom;
mod connect;
mod controllers;
mod grade;
mod grade_pid;
mod graph;
mod launch;
mod new;
mod page;
mod param;
mod plan;
mod probe;
mod robot;
mod router;
mod service;
mod sim;
mod supervise;
mod teach;
mod topic;

use clap::{Parser, Subcommand};

pub(crate) use connect::ConnectArgs;

/// braco: a robot arm framework in the ROS style, over Zenoh, without ROS.
///
/// Start the demo arm with `braco launch`, then look around with `braco node list` and
/// `braco topic echo arm_model/joint_states`.
#[derive(Parser)]
#[command(name = "braco", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Launch nodes from a YAML launch file (none: the built-in demo on arm_model).
    ///
    /// Example: `braco launch` or `braco launch config/demo.launch.yaml --prefix lab/alice`
    Launch(launch::LaunchArgs),
    /// The teach panel: the robot, and a web page that drives and watches it (sliders, a
    /// Cartesian target with every IK branch, the e-stop, the 3D view), in any browser.
    ///
    /// Example: `braco teach`, `braco teach ur5 --port 8080`, `braco teach --classroom class/`
    Teach(teach::TeachArgs),
    /// Run one node.
    ///
    /// Example: `braco run kinematics --robot ur5`, `braco run logger --spawn`
    Run(launch::RunArgs),
    /// Topics: list, echo, publish, measure rates.
    #[command(subcommand)]
    Topic(topic::TopicCommand),
    /// Nodes: list the nodes on the network.
    #[command(subcommand)]
    Node(graph::NodeCommand),
    /// Services: call one.
    #[command(subcommand)]
    Service(service::ServiceCommand),
    /// Parameters: list, get and set a node's parameters, live.
    #[command(subcommand)]
    Param(param::ParamCommand),
    /// Record every topic of a namespace to a ROS 2 bag (what `ros2 bag record` does): MCAP,
    /// ROS 2 types in CDR with their definitions, as ROS 2 tools and Foxglove read them.
    ///
    /// Example: `braco record arm_model -o run1 --duration 10` (a folder), `-o run1.mcap` (one file)
    Record(bag::RecordArgs),
    /// Put a bag back on Zenoh, with its timing (what `ros2 bag play` does): braco's, or a
    /// ROS 2 bag (MCAP or sqlite3) of joint states, commands, trajectories, TF and clock.
    ///
    /// Example: `braco replay run1 --rate 2`, `braco replay real_arm.db3 --namespace arm_model`
    Replay(bag::ReplayArgs),
    /// Run Zenoh's router, for a classroom or a network without multicast.
    Router(router::RouterArgs),
    /// A classroom: Zenoh configurations with access control for a roster of students.
    #[command(subcommand)]
    Classroom(classroom::ClassroomCommand),
    /// Robot descriptions: info, check, mesh inertia.
    #[command(subcommand)]
    Robot(robot::RobotCommand),
    /// The simulator without Zenoh: headless runs to CSV.
    #[command(subcommand)]
    Sim(sim::SimCommand),
    /// Forward kinematics: the tip pose for joint values.
    ///
    /// Example: `braco fk arm_model 0.5 0.3 -0.6`
    Fk(robot::FkArgs),
    /// Inverse kinematics: joint values for a tip position (and orientation).
    ///
    /// Example: `braco ik arm_model 1.0 0.5 2.0`
    Ik(robot::IkArgs),
    /// Plan a collision-free motion around a scene's obstacles (RRT-Connect, shortcut, timed).
    ///
    /// Example: `braco plan ur5 --scene shelf.yaml --from 0,-1.57,1.57,-1.57,-1.57,0 --to-pose -0.4 0.3 0.3`
    Plan(plan::PlanArgs),
    /// Write a project to start from: `braco new node NAME --kind fk|ik` (the course's assignment).
    #[command(subcommand)]
    New(new::NewCommand),
    /// Grade a student's FK or IK node against braco's kinematics, or a student's PID gains
    /// on the simulated arm's step responses (the PID lab).
    ///
    /// Example: `braco grade fk -- python my_fk/fk_node.py`, `braco grade ik --class lab/`,
    /// `braco grade pid my_gains.yaml --spec overshoot=5%,settling=0.5s,error=0.01`,
    /// `braco grade report lab/` (what the class learned, from every `--class` run)
    Grade(grade::GradeArgs),
}

/// Parses the command line and runs the verb.
pub(crate) fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    if matches!(
        cli.command,
        Command::Robot(_) | Command::Fk(_) | Command::Ik(_) | Command::Plan(_) | Command::Sim(_) | Command::Classroom(_) | Command::New(_)
    ) {
        // What prints and stops: `braco fk … --steps | head` ends quietly when the pipe
        // closes, as a Unix tool does (not for the networked commands, whose sockets need
        // SIGPIPE ignored).
        #[cfg(unix)]
        // SAFETY: before any thread starts; restores the default action.
        unsafe {
            libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        }
    }
    match cli.command {
        Command::Robot(c) => return robot::run(c),
        Command::Fk(a) => return robot::fk(a),
        Command::Ik(a) => return robot::ik(a),
        Command::Plan(a) => return plan::plan(a),
        Command::Sim(c) => return sim::run(c),
        Command::Classroom(c) => return classroom::run(c),
        Command::New(c) => return new::run(c),
        _ => {}
    }
    let rt = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    rt.block_on(async move {
        match cli.command {
            Command::Launch(a) => launch::launch(a).await,
            Command::Teach(a) => teach::run(a).await,
            Command::Run(a) => launch::run(a).await,
            Command::Topic(c) => topic::run(c).await,
            Command::Node(c) => graph::run_node(c).await,
            Command::Service(c) => service::run(c).await,
            Command::Param(c) => param::run(c).await,
            Command::Router(c) => router::run(c).await,
            Command::Record(a) => bag::record(a).await,
            Command::Replay(a) => bag::replay(a).await,
            Command::Grade(a) if a.kind == grade::GradeKind::Report => grade::report(&a),
            Command::Grade(a) if a.node_kind().is_none() => grade_pid::run(&a).await,
            Command::Grade(a) => grade::run(a).await,
            Command::Robot(_)
            | Command::Fk(_)
            | Command::Ik(_)
            | Command::Plan(_)
            | Command::Sim(_)
            | Command::Classroom(_)
            | Command::New(_) => Ok(()),
        }
    })
}

/// Logs to stderr; `RUST_LOG=debug` shows more, `RUST_LOG=zenoh=info` shows Zenoh's own.
pub(crate) fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,zenoh=warn,zenoh_transport=error"));
    // Fails only when a logger is already installed (a test that calls this twice): that one logs.
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init().unwrap_or(());
}

/// A key as a ROS user types it: `/arm_model/joint_states` → `arm_model/joint_states`.
pub(crate) fn ros_key(key: &str) -> String {
    key.trim_start_matches('/').to_string()
}
