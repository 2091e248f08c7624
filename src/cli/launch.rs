//! `braco launch [FILE]` and `braco run NODE`: nodes as tasks in this process.

use std::{path::PathBuf, sync::Arc};

use braco_control::config::ControllerConfig;
use braco_msgs::{services, topics, Format};
use braco_robot::Robot;
use braco_runtime::{Namespace, Node, NodeOptions};
use serde::Deserialize;

use super::{
    supervise::{Restart, Supervised},
    ConnectArgs,
};

/// Where `braco run`'s single node comes from, in error messages.
const COMMAND_LINE: &str = "the command line";

/// The built-in demo launch file.
const DEMO: &str = include_str!("../../config/demo.launch.yaml");

pub(super) use super::controllers::{builtin_controllers, motion_controllers};

/// A controller manager's controllers: its `controllers` file, else the robot's built-in
/// ones, else the file its description's `gazebo_ros2_control` plugin names in `<parameters>`.
fn manager_controllers(
    name: &str,
    params: Option<&serde_yaml_ng::Value>,
    robot: &Robot,
    origin: &str,
    base: &std::path::Path,
) -> anyhow::Result<ControllerConfig> {
    let p: ControlParams = match params {
        Some(v) => {
            serde_yaml_ng::from_value(v.clone()).map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (controller_manager) params: {e}"))?
        }
        None => ControlParams::default(),
    };
    if let Some(path) = &p.controllers {
        let path = if path.is_relative() { base.join(path) } else { path.clone() };
        return Ok(ControllerConfig::from_file(&path)?);
    }
    if let Some(c) = builtin_controllers(&robot.name)? {
        return Ok(c);
    }
    if let Some(file) =
        robot.gazebo_ros_control.as_ref().and_then(|g| g.parameters.as_deref()).map(std::path::Path::new).filter(|f| f.is_file())
    {
        println!("  controller_manager: the controllers the description names (gazebo_ros2_control <parameters>): {}", file.display());
        return Ok(ControllerConfig::from_file(file)?);
    }
    let file = format!("{}_control.yaml", robot.name);
    let how = if origin == COMMAND_LINE {
        format!("--params '{{\"controllers\": \"{file}\"}}'")
    } else {
        format!("`params: {{controllers: {file}}}`")
    };
    println!(
        "  controller_manager: robot `{}` has no built-in controllers and none were given: braco's defaults, a position \
         controller per joint on the simulator's position interface; for your own, give a ROS controller YAML, {how} \
         (config/demo_control.yaml shows the layout)",
        robot.name
    );
    Ok(ControllerConfig::defaults(robot))
}

/// Joint values to show in the hints: a few tenths of a radian, inside each joint's limits.
fn hint_joints(chain: &braco_kinematics::Chain) -> Vec<f64> {
    const SAMPLE: [f64; 7] = [0.5, 0.3, -0.6, 0.4, 0.2, -0.3, 0.1];
    chain.joints().iter().zip(SAMPLE.iter().cycle()).map(|(j, v)| v.clamp(j.lower, j.upper)).collect()
}

/// What to try next, for this robot and these controllers: every value in it is valid here
/// (the IK target is the FK of the FK example, so it is reachable). `motion`: the kinematics
/// node takes fk/goal and ik/goal (a position controller drives every joint).
fn print_hints(ns: &Namespace, robot: &Robot, controllers: Option<&ControllerConfig>, kinds: &[&str], motion: bool, with_viewer: bool) {
    let fmt = |v: &[f64]| v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>();
    println!("  braco node list");
    println!("  braco topic echo {}", topics::JOINT_STATES.key(ns));
    // The position controller of the joint nearest the root (the map is sorted by name).
    let position_controller = controllers.and_then(|c| {
        let rank =
            |joint: Option<&str>| joint.and_then(|j| robot.joint_id(j)).map_or(usize::MAX, |j| robot.path_to(robot.joints[j].child).len());
        c.position_controllers().min_by_key(|(_, c)| rank(c.joint.as_deref()))
    });
    if let (Some((name, spec)), true) = (position_controller, kinds.contains(&"controller_manager")) {
        let value = spec
            .joint
            .as_deref()
            .and_then(|j| robot.joint_id(j))
            .map_or(0.3, |j| 0.3f64.clamp(robot.joints[j].limits.lower, robot.joints[j].limits.upper));
        if let Ok(command) = topics::controller_command(name) {
            println!("  braco topic pub {} {value}", command.key(ns));
        }
    }
    if let (true, Ok(chain)) = (kinds.contains(&"kinematics"), braco_kinematics::Chain::new(robot, None)) {
        let q = hint_joints(&chain);
        let p = chain.fk_unchecked(&q).translation.vector;
        let (q, p) = (fmt(&q), fmt(p.as_slice()));
        println!("  braco service call {} '{{\"position\": [{}]}}'", services::FK_COMPUTE.key(ns), q.join(", "));
        println!("  braco service call {} '{{\"position\": [{}]}}'", services::IK_SOLVE.key(ns), p.join(", "));
        if motion && kinds.contains(&"controller_manager") {
            println!(
                "  python examples/python/move_joints.py {} --namespace {ns}   # FK goal (pip install eclipse-zenoh==1.10.2)",
                q.join(" ")
            );
            println!("  python examples/python/move_to.py {} --namespace {ns}       # IK goal", p.join(" "));
        }
    }
    if !with_viewer {
        println!("  (next time, `braco launch --spawn` shows the arm and its plots in rerun: pip install rerun-sdk==0.36.3)");
    }
}

/// Without braco's kinematics node: how to bring and check your own.
fn print_own_node_hints(ns: &Namespace, robot: &Robot) {
    let name = &robot.name;
    println!("  no kinematics node here: start your own, which takes {} and {}:", topics::FK_GOAL.key(ns), topics::IK_GOAL.key(ns));
    println!("    braco new node my_fk --kind fk --robot {name}   # a skeleton to fill in");
    println!("    BRACO_NAMESPACE={ns} python my_fk/fk_node.py");
    println!("    braco grade fk --robot {name} --namespace {ns}   # then check it");
}

/// The controller manager's parameters in a launch file.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ControlParams {
    /// A ROS controller YAML file (relative to the launch file); default: the built-in one
    /// for the robot (config/demo_control.yaml, ur5_control.yaml, panda_control.yaml).
    #[serde(default)]
    controllers: Option<PathBuf>,
}

/// The logger's parameters in a launch file; the command line's --save, --spawn and a
/// rerun --connect add to them.
#[derive(Debug, Deserialize, Default, Clone)]
#[serde(deny_unknown_fields)]
struct LoggerParams {
    /// An .rrd file to write (relative to the current folder).
    #[serde(default)]
    save: Option<PathBuf>,
    /// Start the rerun viewer on this machine.
    #[serde(default)]
    spawn: bool,
    /// A rerun viewer's address: `rerun+http://HOST:9876/proxy`.
    #[serde(default)]
    connect: Option<String>,
    /// The robot namespaces to show in one recording (a classroom); default: the node's own.
    #[serde(default)]
    namespaces: Vec<String>,
}

/// Where the recording goes, from the command line (launch and run).
#[derive(clap::Args, Debug, Clone, Default)]
pub(super) struct ViewerArgs {
    /// Record the arm to this .rrd file (adds a logger node; open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Show the arm in the rerun viewer, started on this machine (adds a logger node).
    #[arg(long)]
    pub spawn: bool,
    /// Serve the recording over gRPC at this address (the teach page's 3D view), for a
    /// logger that `braco launch --web` supervises.
    #[arg(long, hide = true, value_name = "ADDR")]
    pub serve: Option<std::net::SocketAddr>,
    /// The web page origins allowed to read `--serve` (`http://*:8080`).
    #[arg(long, hide = true)]
    pub serve_origin: Vec<String>,
}

/// The kinds of node braco runs, as a launch file's `node:` and `braco run KIND` name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(try_from = "String")]
#[value(rename_all = "snake_case")]
pub(super) enum NodeKind {
    /// rerun: the arm, its path and its plots, live (--spawn, --connect
    /// rerun+http://HOST:9876/proxy) or to a file (--save FILE.rrd).
    Logger,
    /// ros_control controllers from the ROS controller YAML: joint_states,
    /// <controller>/command|state.
    ControllerManager,
    /// rapier physics: hardware/state, hardware/effort, tf, clock, sim/reset|pause|step.
    Sim,
    /// FK/IK services and ee_pose, and the fk/goal and ik/goal motions.
    Kinematics,
    /// The ROS 2 face: joint_states, /tf, /tf_static, robot_description, /clock and ee_pose
    /// as ROS 2 messages for zenoh-bridge-ros2dds; trajectories and commands back.
    Ros2,
}

impl NodeKind {
    /// What it does, in a line.
    fn describe(self) -> &'static str {
        match self {
            NodeKind::Logger => {
                "rerun: the arm, its path and its plots, live (--spawn, --connect rerun+http://HOST:9876/proxy) or to a file (--save FILE.rrd)"
            }
            NodeKind::ControllerManager => "ros_control controllers from the ROS controller YAML: joint_states, <controller>/command|state",
            NodeKind::Sim => "rapier physics: hardware/state, hardware/effort, tf, clock, sim/reset|pause|step",
            NodeKind::Kinematics => "FK/IK services and ee_pose",
            NodeKind::Ros2 => "the ROS 2 face: joint_states, /tf, /tf_static, robot_description, /clock, ee_pose for zenoh-bridge-ros2dds; trajectories and commands back",
        }
    }

    /// As a launch file writes it.
    pub(super) fn as_str(self) -> &'static str {
        match self {
            NodeKind::Logger => "logger",
            NodeKind::ControllerManager => "controller_manager",
            NodeKind::Sim => "sim",
            NodeKind::Kinematics => "kinematics",
            NodeKind::Ros2 => "ros2",
        }
    }
}

impl TryFrom<String> for NodeKind {
    type Error = String;
    /// A launch file's `node:`; an unknown kind is named with every kind braco has.
    fn try_from(kind: String) -> Result<Self, String> {
        use clap::ValueEnum;
        NodeKind::value_variants().iter().copied().find(|k| k.as_str() == kind).ok_or_else(|| {
            let known: Vec<String> = NodeKind::value_variants().iter().map(|k| format!("{k} ({})", k.describe())).collect();
            format!("unknown kind `{kind}`; braco has: {}", known.join(", "))
        })
    }
}

impl std::fmt::Display for NodeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A launch file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LaunchFile {
    /// A built-in robot or a path.
    robot: String,
    /// xacro arguments (`hand: "false"`), as `NAME:=VALUE` on a ROS command line.
    #[serde(default)]
    robot_args: std::collections::BTreeMap<String, serde_yaml_ng::Value>,
    /// Key prefix; default from the URDF.
    #[serde(default)]
    namespace: Option<String>,
    /// What the publishers send.
    #[serde(default)]
    format: Option<Format>,
    /// Add the ROS 2 face (a `ros2` node), as `--ros2` does.
    #[serde(default)]
    ros2: bool,
    nodes: Vec<NodeEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeEntry {
    name: String,
    node: NodeKind,
    /// The node's parameters (each kind has its own, checked when it starts).
    #[serde(default)]
    params: Option<serde_yaml_ng::Value>,
    /// `on-failure`: the node runs in a process of its own and is started again when it
    /// dies (see `supervise`); default `never`: a task of the launch process.
    #[serde(default)]
    restart: Restart,
}

/// The simulator's parameters in a launch file.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct SimParams {
    /// realtime, fast or lockstep.
    #[serde(default)]
    mode: Option<braco_sim::node::Mode>,
    /// Realtime mode: simulated seconds per wall second.
    #[serde(default)]
    real_time_factor: Option<f64>,
    /// Hz.
    #[serde(default)]
    tf_rate: Option<f64>,
    /// s, physics step.
    #[serde(default)]
    dt: Option<f64>,
    /// Initial joint positions, rad or m.
    #[serde(default)]
    initial: Option<Vec<f64>>,
    /// Start paused.
    #[serde(default)]
    paused: Option<bool>,
    /// s without a command before the simulator brakes (0: never).
    #[serde(default)]
    command_timeout: Option<f64>,
    /// s the simulation may run past the newest state its controllers answered (0: no limit).
    #[serde(default)]
    max_control_delay: Option<f64>,
}

/// How a launch runs its nodes: `braco launch`'s and `braco teach`'s.
#[derive(clap::Args, Debug, Clone, Default)]
pub(super) struct LaunchOptions {
    /// Prefix every key of every node, e.g. `lab/alice` (a classroom): the robot's keys
    /// become `lab/alice/arm_model/…`. `--namespace` is the same flag.
    #[arg(long, env = "BRACO_PREFIX", visible_alias = "namespace")]
    pub prefix: Option<String>,
    /// Publish JSON instead of postcard (for scripts without the codec module).
    #[arg(long)]
    pub json: bool,
    /// The restart policy of every node whose entry has none: `on-failure` runs each node in
    /// a process of its own, started again when it dies.
    #[arg(long, value_enum)]
    pub restart: Option<Restart>,
    /// Leave out the nodes of this kind (repeatable): `--without kinematics` runs the arm for
    /// your own FK/IK node (see `braco new node`).
    #[arg(long, value_name = "KIND")]
    pub without: Vec<String>,
    /// Add the ROS 2 face (a `ros2` node): the arm's topics for Zenoh's ROS 2 bridge
    /// (docs/ros2.md).
    #[arg(long)]
    pub ros2: bool,
}

#[derive(clap::Args)]
pub(super) struct LaunchArgs {
    /// A launch file (YAML); none runs the built-in demo (config/demo.launch.yaml).
    pub file: Option<PathBuf>,
    /// xacro arguments for the robot, `NAME:=VALUE` (after the file, or alone): they take the
    /// place of the file's `robot_args` of the same name.
    pub robot_args: Vec<String>,
    #[command(flatten)]
    pub options: LaunchOptions,
    /// Serve the teach page too: drive and watch the arm from a browser (`braco teach` is the
    /// same with the robot as its argument).
    #[arg(long)]
    pub web: bool,
    #[command(flatten)]
    pub web_args: super::page::WebArgs,
    #[command(flatten)]
    pub viewer: ViewerArgs,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

#[derive(clap::Args)]
pub(super) struct RunArgs {
    /// The node to run.
    pub node: NodeKind,
    /// A built-in robot or a .urdf/.xacro file.
    #[arg(long, default_value = "arm_model")]
    pub robot: String,
    /// The namespace (default: from the URDF, else the robot's name).
    #[arg(long)]
    pub namespace: Option<String>,
    /// Publish JSON instead of postcard.
    #[arg(long)]
    pub json: bool,
    /// The node's parameters as JSON, as in a launch file: `'{"mode": "fast"}'`.
    #[arg(long)]
    pub params: Option<String>,
    /// xacro arguments for the robot, `NAME:=VALUE`.
    pub robot_args: Vec<String>,
    /// The node's name (default: its kind); set by `braco launch` for a node it supervises,
    /// which leaves the hints to the launch.
    #[arg(long, hide = true)]
    pub name: Option<String>,
    /// The folder relative paths in --params are taken from (a launch file's).
    #[arg(long, hide = true)]
    pub base: Option<PathBuf>,
    /// The controller file whose position controllers the kinematics node commands.
    #[arg(long, hide = true)]
    pub controllers: Option<PathBuf>,
    #[command(flatten)]
    pub viewer: ViewerArgs,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

pub(super) async fn launch(args: LaunchArgs) -> anyhow::Result<()> {
    launch_robot(args, None).await
}

/// `launch`, with the demo's nodes on `robot` instead of arm_model when it is given (`braco
/// teach ur5`): the simulator then starts from the robot's own initial positions.
pub(super) async fn launch_robot(mut args: LaunchArgs, robot: Option<String>) -> anyhow::Result<()> {
    // `braco launch name:=value`: an argument, not a file.
    if let Some(word) = args.file.as_ref().and_then(|f| f.to_str()).filter(|w| w.contains(":=")).map(str::to_string) {
        args.file = None;
        args.robot_args.insert(0, word);
    }
    let (text, origin) = match &args.file {
        Some(p) => (std::fs::read_to_string(p).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", p.display()))?, p.display().to_string()),
        None => (DEMO.to_string(), "the built-in demo (config/demo.launch.yaml)".to_string()),
    };
    let mut file: LaunchFile = serde_yaml_ng::from_str(&text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
    if args.web {
        // A page that cannot be served (its token, its certificate) is said before any node starts.
        args.web_args.check(args.connect.config.as_deref())?;
    }
    if let Some(robot) = robot {
        if robot != file.robot {
            for n in file.nodes.iter_mut().filter(|n| n.node == NodeKind::Sim) {
                if let Some(serde_yaml_ng::Value::Mapping(m)) = &mut n.params {
                    m.remove("initial");
                }
            }
        }
        file.robot = robot;
    }
    let base = args.file.as_ref().and_then(|p| p.parent().map(|d| d.to_path_buf())).unwrap_or_else(|| PathBuf::from("."));
    // --json, then BRACO_FORMAT, then the file's `format`.
    let format = match (args.options.json, std::env::var_os("BRACO_FORMAT")) {
        (true, _) => Format::Json,
        (false, Some(_)) => NodeOptions::from_env()?.format,
        (false, None) => file.format.unwrap_or_default(),
    };
    let mut nodes = file.nodes;
    for kind in &args.options.without {
        anyhow::ensure!(
            nodes.iter().any(|n| n.node.as_str() == kind),
            "--without {kind}: {origin} has no `{kind}` node; its nodes are: {}",
            nodes.iter().map(|n| format!("{} ({})", n.name, n.node)).collect::<Vec<_>>().join(", ")
        );
        nodes.retain(|n| n.node.as_str() != kind);
    }
    if (args.options.ros2 || file.ros2) && !nodes.iter().any(|n| n.node == NodeKind::Ros2) {
        nodes.push(NodeEntry { name: "ros2".into(), node: NodeKind::Ros2, params: None, restart: Restart::Never });
    }
    let wants_viewer =
        args.viewer.save.is_some() || args.viewer.spawn || !args.connect.viewer_urls().is_empty() || (args.web && cfg!(feature = "logger"));
    if wants_viewer && !nodes.iter().any(|n| n.node == NodeKind::Logger) {
        nodes.push(NodeEntry { name: "logger".into(), node: NodeKind::Logger, params: None, restart: Restart::Never });
    }
    if let Some(policy) = args.options.restart {
        for n in nodes.iter_mut().filter(|n| n.restart == Restart::Never) {
            n.restart = policy;
        }
    }
    let robot = robot_path(&file.robot, &base);
    let (rest, given) = super::robot::split_xacro_args(&args.robot_args)?;
    anyhow::ensure!(rest.is_empty(), "`{}`: after the launch file, give xacro arguments as NAME:=VALUE", rest.join(" "));
    for (k, v) in given {
        file.robot_args.insert(k, serde_yaml_ng::Value::String(v));
    }
    let robot_args: Vec<(String, String)> = file
        .robot_args
        .iter()
        .map(|(k, v)| match v {
            serde_yaml_ng::Value::String(s) => (k.clone(), s.clone()),
            other => (k.clone(), serde_yaml_ng::to_string(other).unwrap_or_default().trim().to_string()),
        })
        .collect();
    let plan = Plan {
        connect: &args.connect,
        viewer: &args.viewer,
        robot: RobotArg { robot: &robot, args: &robot_args },
        namespace: file.namespace.as_deref(),
        prefix: args.options.prefix.as_deref(),
        format,
        nodes: &nodes,
        origin: &origin,
        base: &base,
        controllers: None,
        hints: true,
        quiet: false,
        web: args.web.then_some(&args.web_args),
    };
    start(plan, braco_runtime::shutdown_signal()).await
}

/// A launch file's robot: a relative path is taken from the file's folder, as its controller
/// files are (then from the working folder, as before); a built-in name stays as it is.
fn robot_path(robot: &str, base: &std::path::Path) -> String {
    let from_file = base.join(robot);
    if std::path::Path::new(robot).is_relative() && from_file.is_file() {
        from_file.display().to_string()
    } else {
        robot.to_string()
    }
}

pub(super) async fn run(args: RunArgs) -> anyhow::Result<()> {
    let format = if args.json { Format::Json } else { NodeOptions::from_env()?.format };
    let params = match &args.params {
        Some(p) => Some(serde_yaml_ng::from_str(p).map_err(|e| anyhow::anyhow!("--params: {e}"))?),
        None => None,
    };
    let name = args.name.clone().unwrap_or_else(|| args.node.to_string());
    let nodes = vec![NodeEntry { name, node: args.node, params, restart: Restart::Never }];
    let (rest, robot_args) = super::robot::split_xacro_args(&args.robot_args)?;
    anyhow::ensure!(rest.is_empty(), "`{}`: give xacro arguments as NAME:=VALUE", rest.join(" "));
    let base = args.base.clone().unwrap_or_else(|| PathBuf::from("."));
    let plan = Plan {
        connect: &args.connect,
        viewer: &args.viewer,
        robot: RobotArg { robot: &args.robot, args: &robot_args },
        namespace: args.namespace.as_deref(),
        prefix: None,
        format,
        nodes: &nodes,
        origin: COMMAND_LINE,
        base: &base,
        controllers: args.controllers.as_deref(),
        hints: args.name.is_none(),
        quiet: false,
        web: None,
    };
    start(plan, braco_runtime::shutdown_signal()).await
}

/// What the arm of `braco grade` runs besides the simulator.
pub(super) struct GraderArm {
    /// The controller file (none: the robot's own).
    pub controllers: Option<PathBuf>,
    /// braco's kinematics node too.
    pub kinematics: bool,
    /// The simulator starts paused: an assignment that never moves the arm (planning asks
    /// the kinematics node's scene only) leaves the physics idle instead of stepping it as
    /// fast as the controllers answer.
    pub paused: bool,
}

/// The arm for `braco grade`: the simulator in lockstep (as fast as the controllers answer,
/// the same run for the same goals) and the robot's controllers, with braco's kinematics
/// node if `arm.kinematics` (the Jacobian and planning assignments keep it), in this process,
/// until `stop` is sent or dropped.
///
/// It runs on a Tokio runtime of its own with one worker thread: the simulator and its
/// controller manager hand every step to each other there without waking another thread.
/// On the grader's own runtime each of the thousand steps of a simulated second crossed
/// between worker threads twice, and a grading of 50 FK cases took 1.4 times as long
/// (docs/benchmarks.md, "Grading one student").
pub(super) fn spawn_grader_arm(
    robot: String,
    namespace: Namespace,
    connect: ConnectArgs,
    arm: GraderArm,
    stop: tokio::sync::oneshot::Receiver<()>,
) -> tokio::task::JoinHandle<anyhow::Result<()>> {
    tokio::task::spawn_blocking(move || {
        // Zenoh needs a multi-thread runtime; one worker keeps the lockstep on one thread.
        let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(1).thread_name("grader-arm").enable_all().build()?;
        // A dropped sender (the grader gone) stops the arm as a sent stop does.
        let until = async move { stop.await.unwrap_or(()) };
        runtime.block_on(simulate(&robot, &namespace, &connect, arm, until))
    })
}

async fn simulate(
    robot: &str,
    namespace: &Namespace,
    connect: &ConnectArgs,
    arm: GraderArm,
    until: impl std::future::Future<Output = ()>,
) -> anyhow::Result<()> {
    let GraderArm { controllers, kinematics, paused } = arm;
    let sim = serde_yaml_ng::from_str(&format!("{{mode: lockstep, tf_rate: 10, paused: {paused}}}"))?;
    let manager = controllers.map(|file| {
        let mut params = serde_yaml_ng::Mapping::new();
        params.insert("controllers".into(), file.display().to_string().into());
        serde_yaml_ng::Value::Mapping(params)
    });
    let mut nodes = vec![
        NodeEntry { name: "sim".into(), node: NodeKind::Sim, params: Some(sim), restart: Restart::Never },
        NodeEntry { name: "controller_manager".into(), node: NodeKind::ControllerManager, params: manager, restart: Restart::Never },
    ];
    if kinematics {
        nodes.push(NodeEntry { name: "kinematics".into(), node: NodeKind::Kinematics, params: None, restart: Restart::Never });
    }
    let plan = Plan {
        connect,
        viewer: &ViewerArgs::default(),
        robot: RobotArg { robot, args: &[] },
        namespace: Some(namespace.as_str()),
        prefix: None,
        format: Format::Postcard,
        nodes: &nodes,
        origin: COMMAND_LINE,
        base: std::path::Path::new("."),
        controllers: None,
        hints: false,
        quiet: true,
        web: None,
    };
    start(plan, until).await
}

/// The robot to start: a built-in name or a file, and its xacro arguments.
struct RobotArg<'a> {
    robot: &'a str,
    args: &'a [(String, String)],
}

/// What `start` runs, from a launch file or the command line.
struct Plan<'a> {
    connect: &'a ConnectArgs,
    viewer: &'a ViewerArgs,
    robot: RobotArg<'a>,
    /// The robot's namespace; default from the description.
    namespace: Option<&'a str>,
    /// Put before the namespace (a classroom's `lab/alice`).
    prefix: Option<&'a str>,
    format: Format,
    nodes: &'a [NodeEntry],
    /// The launch file, or [`COMMAND_LINE`], for messages.
    origin: &'a str,
    /// Relative paths in the nodes' parameters are taken from here.
    base: &'a std::path::Path,
    /// The controllers the kinematics node commands when no controller manager is in
    /// `nodes` (a supervised kinematics node gets its launch's).
    controllers: Option<&'a std::path::Path>,
    /// Print what to try next (not for a node `braco launch` supervises).
    hints: bool,
    /// Print nothing (the arm `braco grade` runs for itself).
    quiet: bool,
    /// Serve the teach page (`--web`).
    web: Option<&'a super::page::WebArgs>,
}

impl Plan<'_> {
    /// `braco run …` for one supervised node: the same robot, namespace (already prefixed),
    /// format, connection, recording and controllers as the launch.
    /// `hub`: the launch process's loopback endpoint, which peers connect to (None in
    /// client mode: children go through the router as the launch does).
    fn child_args(&self, entry: &NodeEntry, ns: &Namespace, controllers: Option<&ControllerConfig>, hub: Option<&str>) -> Vec<String> {
        let mut a: Vec<String> = vec!["run".into(), entry.node.to_string()];
        a.extend(self.robot.args.iter().map(|(k, v)| format!("{k}:={v}")));
        a.extend(["--name".into(), entry.name.clone(), "--robot".into(), self.robot.robot.into(), "--namespace".into(), ns.to_string()]);
        let base = self.base.canonicalize().unwrap_or_else(|_| self.base.to_path_buf());
        a.extend(["--base".into(), base.display().to_string()]);
        if let Some(p) = &entry.params {
            a.extend(["--params".into(), serde_json::to_string(p).unwrap_or_default()]);
        }
        if self.format == Format::Json {
            a.push("--json".into());
        }
        if let Some(file) = controllers.map(|c| std::path::Path::new(&c.source)).filter(|f| f.is_file()) {
            a.extend(["--controllers".into(), file.display().to_string()]);
        }
        let c = self.connect;
        if let Some(m) = c.mode {
            a.extend(["--mode".into(), m.as_str().into()]);
        }
        if let Some(hub) = hub {
            // Reachable by the other peers, who hear of it from the launch process (gossip).
            a.extend(["--connect".into(), hub.into(), "--listen".into(), "tcp/[::]:0".into()]);
        }
        for e in &c.connect {
            a.extend(["--connect".into(), e.clone()]);
        }
        if let Some(f) = &c.config {
            a.extend(["--config".into(), f.display().to_string()]);
        }
        if c.no_multicast {
            a.push("--no-multicast".into());
        }
        if entry.node == NodeKind::Logger {
            if let Some(f) = &self.viewer.save {
                a.extend(["--save".into(), f.display().to_string()]);
            }
            if self.viewer.spawn {
                a.push("--spawn".into());
            }
            if let Some(serve) = &self.viewer.serve {
                a.extend(["--serve".into(), serve.to_string()]);
            }
            for o in &self.viewer.serve_origin {
                a.extend(["--serve-origin".into(), o.clone()]);
            }
        }
        a
    }
}

/// `println!` unless the plan is quiet (the arm `braco grade` runs, whose stdout is the report).
macro_rules! say {
    ($quiet:expr, $($t:tt)*) => {
        if !$quiet {
            println!($($t)*);
        }
    };
}

/// Runs the plan's nodes until `shutdown` completes.
async fn start(plan: Plan<'_>, shutdown: impl std::future::Future<Output = ()>) -> anyhow::Result<()> {
    // The teach page's 3D view reads the logger's recording from its gRPC server.
    let with_page_viewer = plan.web.is_some() && cfg!(feature = "logger") && plan.nodes.iter().any(|n| n.node == NodeKind::Logger);
    let mut viewer = plan.viewer.clone();
    if let (true, Some(web)) = (with_page_viewer, plan.web) {
        viewer.serve = Some(web.recording()?);
        viewer.serve_origin = web.page_origins();
    }
    let plan = Plan { viewer: &viewer, ..plan };
    let Plan { viewer, namespace, prefix, format, nodes, origin, base, quiet, .. } = plan;
    let robot = &plan.robot;
    let (connect, hub) = with_hub(plan.connect, nodes)?;
    let connect = &connect;
    say!(quiet, "loading robot {}", robot.robot);
    let robot = Arc::new(Robot::load_with_args(robot.robot, robot.args)?);
    for w in &robot.warnings {
        say!(quiet, "  warning: {}: {w}", robot.source.display());
    }
    let ns_name = namespace
        .map(str::to_string)
        .or_else(|| robot.gazebo_ros_control.as_ref().and_then(|g| g.robot_namespace.clone()))
        .unwrap_or_else(|| robot.name.clone());
    let ns = Namespace::new(&ns_name)?.prefixed(prefix.unwrap_or(""))?;
    say!(quiet, "opening the Zenoh session");
    let session = connect.open().await?;
    let mut running = Running::default();
    let mut keep = Vec::new();
    // Every controller manager's file, read before any node starts; the first one's
    // controllers (else the robot's built-in ones) are those the kinematics node commands,
    // wherever it is listed.
    let configs = nodes
        .iter()
        .map(|n| match n.node {
            NodeKind::ControllerManager => manager_controllers(&n.name, n.params.as_ref(), &robot, origin, base).map(Some),
            _ => Ok(None),
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let controllers = match (configs.iter().flatten().next(), plan.controllers) {
        (Some(c), _) => Some(c.clone()),
        (None, Some(file)) => Some(ControllerConfig::from_file(file)?),
        (None, None) => builtin_controllers(&robot.name)?,
    };
    let (stop, stopped) = tokio::sync::watch::channel(false);
    let mut supervised = Vec::new();
    for (entry, config) in nodes.iter().zip(configs) {
        let NodeEntry { name, node: kind, restart, .. } = entry;
        if *restart == Restart::OnFailure {
            if *kind == NodeKind::Kinematics {
                running.motion |=
                    braco_kinematics::Chain::new(&robot, None).is_ok_and(|c| motion_controllers(&c, controllers.as_ref()).is_some());
            }
            let args = plan.child_args(entry, &ns, controllers.as_ref(), hub.as_deref());
            let node = Supervised { label: format!("/{ns}/{name} ({kind})"), args };
            supervised.push(tokio::spawn(super::supervise::supervise(node, stopped.clone())));
            continue;
        }
        let node = Node::new(&session, &ns, name, NodeOptions { format }).await?;
        let here = Here { robot: &robot, controllers: controllers.as_ref(), origin, base, quiet, viewer, connect };
        start_node(&mut running, &node, entry, config, &here).await?;
        say!(quiet, "started node /{ns}/{name} ({kind})");
        keep.push(node);
    }
    if plan.hints {
        say!(quiet, "\nrunning {} node(s) in namespace {ns}; try, in another terminal:", nodes.len());
        let kinds: Vec<&str> = nodes.iter().map(|n| n.node.as_str()).collect();
        print_hints(&ns, &robot, controllers.as_ref(), &kinds, running.motion, kinds.contains(&"logger"));
        if !kinds.contains(&"kinematics") && kinds.contains(&"controller_manager") {
            print_own_node_hints(&ns, &robot);
        }
    }
    let page = match plan.web {
        Some(web) => {
            let options = super::page::PageOptions {
                web,
                with_viewer: with_page_viewer,
                teacher: None,
                zenoh_config: plan.connect.config.as_deref(),
            };
            Some(super::page::serve(&session, &ns, &robot, controllers.as_ref(), &options).await?)
        }
        None => None,
    };
    if plan.hints {
        say!(quiet, "Ctrl-C stops.");
    }
    shutdown.await;
    drop(page);
    say!(quiet, "stopping");
    // Every supervisor holds a receiver until its child has stopped.
    if stop.send(true).is_err() {
        tracing::debug!("no supervised node was running");
    }
    for s in supervised {
        if let Err(e) = s.await {
            eprintln!("a node's supervisor stopped with a panic: {e}");
        }
    }
    for t in &running.tasks {
        t.abort();
    }
    // Aborted tasks end at their next await: wait for that (briefly), so that none still
    // publishes when the session closes ("session closed" warnings at every grader's end).
    let ended = futures::future::join_all(running.tasks);
    if tokio::time::timeout(std::time::Duration::from_secs(2), ended).await.is_err() {
        tracing::debug!("a node's task did not end within 2 s of its abort");
    }
    for logger in &running.loggers {
        finish_logger(logger);
    }
    drop(keep);
    braco_runtime::close(&session).await;
    Ok(())
}

/// The launch's connection, and the endpoint its supervised nodes connect to. In peer mode
/// the launch process also listens on a free loopback port for them; in client mode (a
/// classroom) they connect to the router as the launch does.
fn with_hub(connect: &ConnectArgs, nodes: &[NodeEntry]) -> anyhow::Result<(ConnectArgs, Option<String>)> {
    let mut connect = connect.clone();
    if nodes.iter().all(|n| n.restart == Restart::Never) {
        return Ok((connect, None));
    }
    let config = connect.session_config().to_zenoh()?;
    let mode = config.get_json("mode").unwrap_or_default();
    if mode.contains("client") {
        return Ok((connect, None));
    }
    let hub = super::connect::free_loopback_endpoint()?;
    if connect.listen.is_empty() {
        // What the file says, else Zenoh's default for a peer (any address, a free port).
        let listen = config.get_json("listen/endpoints").ok().and_then(|j| serde_json::from_str::<Vec<String>>(&j).ok());
        connect.listen = listen.filter(|l| !l.is_empty()).unwrap_or_else(|| vec!["tcp/[::]:0".into()]);
    }
    connect.listen.push(hub.clone());
    Ok((connect, Some(hub)))
}

/// What the nodes started in this process hold, until the launch stops.
#[derive(Default)]
struct Running {
    tasks: Vec<tokio::task::JoinHandle<()>>,
    loggers: Vec<LoggerHandle>,
    /// Whether a kinematics node takes fk/goal and ik/goal.
    motion: bool,
}

/// What every node of a launch starts from.
struct Here<'a> {
    robot: &'a Arc<Robot>,
    /// The controllers the kinematics node commands.
    controllers: Option<&'a ControllerConfig>,
    origin: &'a str,
    base: &'a std::path::Path,
    quiet: bool,
    viewer: &'a ViewerArgs,
    connect: &'a ConnectArgs,
}

/// Starts `entry`'s node in this process, as `node`; `config`: a controller manager's file.
async fn start_node(
    running: &mut Running,
    node: &Node,
    entry: &NodeEntry,
    config: Option<ControllerConfig>,
    here: &Here<'_>,
) -> anyhow::Result<()> {
    let NodeEntry { name, node: kind, params, .. } = entry;
    let Here { robot, controllers, origin, base, quiet, viewer, connect } = *here;
    let ns = node.namespace();
    match (kind, config) {
        (NodeKind::Kinematics, _) => {
            let world = super::plan::world(robot, params.as_ref(), name, origin, base)?;
            say!(quiet, "  kinematics: plans around {} object(s) (the scene, with the floor)", world.scene_msg(0.0).objects.len());
            running.tasks.extend(braco_kinematics_nodes::spawn(node.clone(), robot.clone(), Some(world.clone())).await?);
            let chain = std::sync::Arc::new(braco_kinematics::Chain::new(robot, None)?);
            match motion_controllers(&chain, controllers) {
                Some(controllers) => {
                    let config = braco_motion::MotionConfig { controllers, world: Some(world), ..Default::default() };
                    let kinematics = Arc::new(braco_motion::BuiltIn(chain.clone()));
                    running.tasks.push(braco_motion::spawn(node.clone(), chain, kinematics, config).await?);
                    running.motion = true;
                }
                None => say!(quiet, "  kinematics: no position controller for every joint, so fk/goal and ik/goal are off"),
            }
        }
        (NodeKind::ControllerManager, Some(config)) => {
            if !config.namespace.is_empty() && config.namespace != ns.as_str().rsplit('/').next().unwrap_or("") {
                say!(
                    quiet,
                    "  note: the controller file's namespace `{}` differs from the node's namespace `{ns}`; using `{ns}`",
                    config.namespace
                );
            }
            say!(quiet, "  controller_manager: {} controller(s) from {}", config.controllers.len(), config.source);
            running
                .tasks
                .push(braco_control::node::spawn(node.clone(), robot.clone(), config, [0.0, 0.0, -braco_sim::STANDARD_GRAVITY]).await?);
        }
        (NodeKind::Sim, _) => {
            let c = sim_config(params.as_ref(), robot, origin, name)?;
            say!(quiet, "  sim: {:?} mode, dt {} s", c.mode, c.physics.dt);
            running.tasks.push(braco_sim::node::spawn(node.clone(), robot.clone(), c).await?);
        }
        (NodeKind::Logger, _) => {
            let mut p: LoggerParams = match params {
                Some(v) => {
                    serde_yaml_ng::from_value(v.clone()).map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (logger) params: {e}"))?
                }
                None => LoggerParams::default(),
            };
            if viewer.save.is_some() {
                p.save = viewer.save.clone();
            }
            p.spawn |= viewer.spawn;
            let serve = viewer.serve.map(|addr| (addr, viewer.serve_origin.clone()));
            if let Some(url) = connect.viewer_urls().into_iter().next() {
                p.connect = Some(url);
            }
            let (logger, tasks) = start_logger(node.clone(), robot.clone(), p, serve, origin, name).await?;
            running.loggers.push(logger);
            running.tasks.extend(tasks);
        }
        (NodeKind::Ros2, _) => {
            let config = ros2_config(ns, params.as_ref(), controllers, origin, name)?;
            let faces = config.topics(ns)?;
            running.tasks.extend(braco_ros2_face::spawn(node.clone(), robot.clone(), config.clone()).await?);
            say!(
                quiet,
                "  ros2: {} topic(s) for zenoh-bridge-ros2dds with `namespace: \"/{}\"` (docs/ros2.md):",
                faces.len(),
                config.prefix
            );
            for f in &faces {
                let arrow = if f.role() == braco_msgs::ros2::Role::Publisher { "<-" } else { "->" };
                say!(quiet, "    {} ({}) {arrow} {}", f.ros.name(), f.ros.ros_type(), f.braco);
            }
        }
        // A controller manager always has its file (read above).
        (NodeKind::ControllerManager, None) => anyhow::bail!("{origin}: node `{name}`: no controller file"),
    }
    Ok(())
}

#[cfg(feature = "logger")]
type LoggerHandle = braco_logger::node::Logger;
#[cfg(not(feature = "logger"))]
type LoggerHandle = ();

#[cfg(feature = "logger")]
async fn start_logger(
    node: Node,
    robot: Arc<Robot>,
    p: LoggerParams,
    serve: Option<(std::net::SocketAddr, Vec<String>)>,
    origin: &str,
    name: &str,
) -> anyhow::Result<(LoggerHandle, Vec<tokio::task::JoinHandle<()>>)> {
    let serve = serve.map(|(addr, allowed_origins)| braco_logger::Serve { addr, allowed_origins });
    let sinks = braco_logger::Sinks { spawn: p.spawn, connect: p.connect, save: p.save, serve };
    let config = braco_logger::LoggerConfig { sinks: sinks.clone(), namespaces: p.namespaces };
    let (logger, tasks) =
        braco_logger::spawn(node, robot, config).await.map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (logger): {e}"))?;
    let mut to = Vec::new();
    if let Some(f) = &sinks.save {
        to.push(format!("file {}", f.display()));
    }
    if let Some(u) = &sinks.connect {
        to.push(format!("viewer {u}"));
    }
    if sinks.spawn {
        to.push("a viewer started here".to_string());
    }
    if let Some(s) = &sinks.serve {
        to.push(format!("viewers that connect to rerun+http://{}/proxy", s.addr));
    }
    println!("  logger: recording to {}", to.join(", "));
    Ok((logger, tasks))
}

/// Completes the recording (the .rrd file gets its footer).
#[cfg(feature = "logger")]
fn finish_logger(logger: &LoggerHandle) {
    println!("  logger: closing the recording");
    logger.finish();
}
#[cfg(not(feature = "logger"))]
fn finish_logger(_: &LoggerHandle) {}

#[cfg(not(feature = "logger"))]
async fn start_logger(
    _: Node,
    _: Arc<Robot>,
    _: LoggerParams,
    _: Option<(std::net::SocketAddr, Vec<String>)>,
    origin: &str,
    name: &str,
) -> anyhow::Result<(LoggerHandle, Vec<tokio::task::JoinHandle<()>>)> {
    anyhow::bail!(
        "{origin}: node `{name}` (logger): this braco was built without the logger; build it with `cargo build --features logger`"
    )
}

/// The ROS 2 face's parameters in a launch file.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Ros2Params {
    /// The key prefix of the face's topics: the bridge's `namespace` (default `ros2`).
    #[serde(default)]
    prefix: Option<String>,
    /// The ROS 2 namespace of the arm's topics (default `/` and braco's namespace).
    #[serde(default)]
    ros_namespace: Option<String>,
}

/// The ROS 2 face's configuration: its parameters, and the controllers it takes commands for.
fn ros2_config(
    ns: &Namespace,
    params: Option<&serde_yaml_ng::Value>,
    controllers: Option<&ControllerConfig>,
    origin: &str,
    name: &str,
) -> anyhow::Result<braco_ros2_face::Ros2Config> {
    let p: Ros2Params = match params {
        Some(v) => serde_yaml_ng::from_value(v.clone()).map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (ros2) params: {e}"))?,
        None => Ros2Params::default(),
    };
    let mut c = braco_ros2_face::Ros2Config::new(ns);
    if let Some(prefix) = p.prefix {
        c.prefix = Namespace::new(&prefix).map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (ros2): prefix: {e}"))?;
    }
    if let Some(ros_ns) = p.ros_namespace {
        anyhow::ensure!(ros_ns.starts_with('/'), "{origin}: node `{name}` (ros2): ros_namespace `{ros_ns}` must start with `/`");
        c.ros_namespace = ros_ns;
    }
    for (controller, spec) in controllers.map(|c| &c.controllers).into_iter().flatten() {
        use braco_control::config::ControllerType as T;
        match spec.kind {
            T::EffortTrajectory | T::PositionTrajectory => c.trajectory_controllers.push(controller.clone()),
            T::EffortPosition | T::EffortVelocity | T::EffortEffort | T::PositionPosition => {
                c.position_controllers.push(controller.clone())
            }
            T::JointState | T::PositionGripper | T::EffortGripper | T::Unknown(_) => {}
        }
    }
    Ok(c)
}

/// The simulator node's configuration from its launch-file `params`, each checked.
fn sim_config(
    params: Option<&serde_yaml_ng::Value>,
    robot: &Robot,
    origin: &str,
    name: &str,
) -> anyhow::Result<braco_sim::node::SimNodeConfig> {
    let p: SimParams = match params {
        Some(v) => serde_yaml_ng::from_value(v.clone()).map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (sim) params: {e}"))?,
        None => SimParams::default(),
    };
    let mut c = braco_sim::node::SimNodeConfig::default();
    if let Some(m) = p.mode {
        c.mode = m;
    }
    if let Some(r) = p.real_time_factor {
        anyhow::ensure!(r > 0.0, "{origin}: node `{name}`: real_time_factor must be positive");
        c.real_time_factor = r;
    }
    if let Some(r) = p.tf_rate {
        anyhow::ensure!(r > 0.0, "{origin}: node `{name}`: tf_rate must be positive (Hz)");
        c.tf_rate = r;
    }
    if let Some(dt) = p.dt {
        anyhow::ensure!(dt > 0.0 && dt <= 0.1, "{origin}: node `{name}`: dt must be in (0, 0.1] s");
        c.physics.dt = dt;
    }
    // The launch file's, else the description's ros2_control initial_value.
    match p.initial {
        Some(q) => c.initial = q,
        None => c.initial = robot.initial_positions(),
    }
    if let Some(pz) = p.paused {
        c.paused = pz;
    }
    if let Some(t) = p.command_timeout {
        anyhow::ensure!(
            t >= 0.0 && t.is_finite(),
            "{origin}: node `{name}`: command_timeout must be 0 (never brake) or a positive number of seconds"
        );
        c.command_timeout = t;
    }
    if let Some(d) = p.max_control_delay {
        anyhow::ensure!(
            d >= 0.0 && d.is_finite(),
            "{origin}: node `{name}`: max_control_delay must be 0 (never wait for the controllers) or a positive number of seconds"
        );
        c.max_control_delay = d;
    }
    Ok(c)
}
