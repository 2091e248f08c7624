//! `braco teach` (and `braco launch --web`): the robot, and a web page that drives and watches
//! it (the `braco-teach` crate); `braco teach --classroom DIR`: the teacher's page of every
//! student's arm, read-only.

use std::{path::PathBuf, sync::Arc};

use braco_robot::Robot;
use braco_runtime::Namespace;

use super::{
    launch::LaunchArgs,
    page::{arm, start_page, PageOptions, WebArgs},
    ConnectArgs,
};

#[derive(clap::Args)]
pub(super) struct TeachArgs {
    /// A built-in robot (arm_model, ur5, panda), a .urdf/.xacro file, or a launch file
    /// (.yaml); none: the built-in demo (arm_model).
    pub what: Option<String>,
    /// xacro arguments for the robot, `NAME:=VALUE`, as for `braco robot` and `braco launch`.
    pub robot_args: Vec<String>,
    /// The teacher's page of every student's arm, read-only: the classroom's folder (from
    /// `braco classroom init`; connects with its teacher.json5). Starts no robot.
    #[arg(long, value_name = "DIR")]
    pub classroom: Option<PathBuf>,
    #[command(flatten)]
    pub options: super::launch::LaunchOptions,
    #[command(flatten)]
    pub web: WebArgs,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

/// Whether `what` names a launch file rather than a robot.
fn is_launch_file(what: &str) -> bool {
    what.ends_with(".yaml") || what.ends_with(".yml")
}

pub(super) async fn run(a: TeachArgs) -> anyhow::Result<()> {
    if let Some(dir) = &a.classroom {
        return teacher(&a, dir).await;
    }
    let mut robot_args = a.robot_args;
    let (file, robot) = match a.what {
        // `braco teach name:=value`: the demo's robot with that argument.
        Some(w) if w.contains(":=") => {
            robot_args.insert(0, w);
            (None, None)
        }
        Some(w) if is_launch_file(&w) => (Some(PathBuf::from(w)), None),
        Some(w) => (None, Some(w)),
        None => (None, None),
    };
    let args =
        LaunchArgs { file, robot_args, options: a.options, web: true, web_args: a.web, viewer: Default::default(), connect: a.connect };
    super::launch::launch_robot(args, robot).await
}

/// `braco teach --classroom DIR`: every student's arm, read-only, and one 3D view of them all.
async fn teacher(a: &TeachArgs, dir: &std::path::Path) -> anyhow::Result<()> {
    let students = super::classroom::students_of(dir)?;
    let what = a.what.clone().unwrap_or_else(|| "arm_model".into());
    anyhow::ensure!(
        !is_launch_file(&what),
        "--classroom: give the class's robot (a built-in name or a .urdf/.xacro), not a launch file: the students launch their own arms"
    );
    let (rest, robot_args) = super::robot::split_xacro_args(&a.robot_args)?;
    anyhow::ensure!(rest.is_empty(), "`{}`: give xacro arguments as NAME:=VALUE", rest.join(" "));
    let robot = Arc::new(Robot::load_with_args(&what, &robot_args)?);
    let controllers = super::controllers::builtin_controllers(&robot.name)?;
    let tail = robot.gazebo_ros_control.as_ref().and_then(|g| g.robot_namespace.clone()).unwrap_or_else(|| robot.name.clone());
    let mut connect = a.connect.clone();
    if connect.config.is_none() {
        connect.config = Some(dir.join("teacher.json5"));
    }
    a.web.check(connect.config.as_deref())?;
    let session = connect.open().await?;
    let arm = arm(&robot, controllers.as_ref())?;
    let mut panels = Vec::new();
    let mut namespaces = Vec::new();
    for s in &students {
        let ns = Namespace::new(&tail)?.prefixed(braco_msgs::classroom::student(s)?.as_str())?;
        namespaces.push(ns.to_string());
        panels.push(Arc::new(braco_teach::Panel::new(&session, ns, arm.clone(), false).await?));
    }
    // One recording of every arm, read by the page's 3D view.
    #[cfg(feature = "logger")]
    let _logger = {
        let ns = braco_msgs::classroom::teacher();
        let node = braco_runtime::Node::new(&session, &ns, "teach_logger", braco_runtime::NodeOptions::default()).await?;
        let sinks = braco_logger::Sinks { serve: Some(a.web.serve()?), ..Default::default() };
        let config = braco_logger::LoggerConfig { sinks, namespaces: namespaces.clone() };
        braco_logger::spawn(node, robot.clone(), config).await.map_err(|e| anyhow::anyhow!("the teacher's logger: {e}"))?
    };
    println!("teach: {} students' arms ({}), read-only", students.len(), namespaces.join(", "));
    let options =
        PageOptions { web: &a.web, with_viewer: cfg!(feature = "logger"), teacher: Some(dir), zenoh_config: connect.config.as_deref() };
    let server = start_page(panels, &options)?;
    println!("Ctrl-C stops.");
    braco_runtime::shutdown_signal().await;
    println!("stopping");
    drop(server);
    braco_runtime::close(&session).await;
    Ok(())
}
