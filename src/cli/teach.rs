//! `braco teach` (and `braco launch --web`): the robot, and a web page that drives and watches
//! it (the `braco-teach` crate); `braco teach --classroom DIR`: the teacher's page of every
//! student's arm, read-only.

use std::{net::SocketAddr, path::PathBuf, sync::Arc};

use braco_control::config::ControllerConfig;
use braco_robot::Robot;
use braco_runtime::Namespace;

use super::{launch::LaunchArgs, ConnectArgs};

/// The teach page's address, from the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct WebArgs {
    /// The teach page's port; the 3D view's recording is served on the next one (PORT + 1).
    #[arg(long, default_value_t = braco_teach::DEFAULT_PORT)]
    pub port: u16,
    /// Where the page listens: 127.0.0.1 (this machine only) or 0.0.0.0 (the lab's other PCs
    /// too; anyone who reaches it can move the arm).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
}

impl Default for WebArgs {
    fn default() -> Self {
        WebArgs { port: braco_teach::DEFAULT_PORT, bind: std::net::Ipv4Addr::LOCALHOST.into() }
    }
}

impl WebArgs {
    /// The page's address.
    pub fn page(&self) -> SocketAddr {
        SocketAddr::new(self.bind, self.port)
    }

    /// The port of the recording's gRPC server, for the page's 3D view: the next one.
    fn recording_port(&self) -> anyhow::Result<u16> {
        self.port.checked_add(1).filter(|_| self.port != 0).ok_or_else(|| {
            anyhow::anyhow!("--port {}: the 3D view's recording takes the next port, so give a port below 65535 (and not 0)", self.port)
        })
    }

    /// The recording's gRPC server, checked free.
    pub fn recording(&self) -> anyhow::Result<SocketAddr> {
        let port = self.recording_port()?;
        let addr = SocketAddr::new(self.bind, port);
        // rerun's server reports a port it cannot take only in its own log: ask first.
        std::net::TcpListener::bind(addr).map_err(|e| {
            anyhow::anyhow!(
                "--port {}: the 3D view's recording is served on port {port}, which is taken ({e}); try another --port",
                self.port
            )
        })?;
        Ok(addr)
    }

    /// The web origins that may read the recording: the page, from whatever address it is opened.
    pub fn page_origins(&self) -> Vec<String> {
        vec![format!("http://*:{}", self.port)]
    }

    /// The logger's server of the recording, readable by the page.
    #[cfg(feature = "logger")]
    pub fn serve(&self) -> anyhow::Result<braco_logger::Serve> {
        Ok(braco_logger::Serve { addr: self.recording()?, allowed_origins: self.page_origins() })
    }
}

#[derive(clap::Args)]
pub struct TeachArgs {
    /// A built-in robot (arm_model, ur5, panda), a .urdf/.xacro file, or a launch file
    /// (.yaml); none: the built-in demo (arm_model).
    pub what: Option<String>,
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

pub async fn run(a: TeachArgs) -> anyhow::Result<()> {
    if let Some(dir) = &a.classroom {
        return teacher(&a, dir).await;
    }
    let (file, robot) = match a.what {
        Some(w) if is_launch_file(&w) => (Some(PathBuf::from(w)), None),
        Some(w) => (None, Some(w)),
        None => (None, None),
    };
    let args = LaunchArgs { file, options: a.options, web: true, web_args: a.web, viewer: Default::default(), connect: a.connect };
    super::launch::launch_robot(args, robot).await
}

/// The page's files: braco's own, and rerun's web viewer where the logger is built in.
fn viewer_files() -> Vec<braco_teach::StaticFile> {
    #[cfg(feature = "logger")]
    match braco_logger::web::viewer_files() {
        Ok(files) => {
            return files
                .into_iter()
                .map(|f| braco_teach::StaticFile {
                    path: f.name.to_string(),
                    content_type: f.content_type.to_string(),
                    bytes: Arc::new(f.bytes),
                })
                .collect()
        }
        Err(e) => eprintln!("  teach: no 3D view: {e}"),
    }
    Vec::new()
}

/// Serves the page of the arm under `ns` (the launch's), until the returned server drops.
pub async fn serve(
    session: &zenoh::Session,
    ns: &Namespace,
    robot: &Arc<Robot>,
    controllers: Option<&ControllerConfig>,
    web: &WebArgs,
    with_viewer: bool,
) -> anyhow::Result<braco_teach::TeachServer> {
    let panel = Arc::new(braco_teach::Panel::new(session, ns.clone(), arm(robot, controllers)?, true).await?);
    start_page(vec![panel], web, with_viewer, false)
}

/// The page's model of the arm.
fn arm(robot: &Arc<Robot>, controllers: Option<&ControllerConfig>) -> anyhow::Result<Arc<braco_teach::Arm>> {
    Ok(Arc::new(braco_teach::Arm::new(robot, controllers).map_err(|e| anyhow::anyhow!("the teach page: {e}"))?))
}

/// Serves `panels` (the first is the page's own arm) and says where.
fn start_page(
    panels: Vec<Arc<braco_teach::Panel>>,
    web: &WebArgs,
    with_viewer: bool,
    teacher: bool,
) -> anyhow::Result<braco_teach::TeachServer> {
    let config = braco_teach::TeachConfig {
        bind: web.page(),
        panels,
        viewer_files: if with_viewer { viewer_files() } else { Vec::new() },
        viewer_grpc_port: if with_viewer { Some(web.recording_port()?) } else { None },
        teacher,
    };
    let server = braco_teach::TeachServer::start(config, tokio::runtime::Handle::current())?;
    println!("  teach: the page is at {}", page_url(&web.page(), server.addr()));
    Ok(server)
}

/// The address to open: this machine's name for it where the page listens on every address.
fn page_url(asked: &SocketAddr, bound: SocketAddr) -> String {
    if asked.ip().is_unspecified() {
        format!("http://127.0.0.1:{}/ (and from the lab's other PCs, this machine's address, port {})", bound.port(), bound.port())
    } else {
        format!("http://{bound}/")
    }
}

/// `braco teach --classroom DIR`: every student's arm, read-only, and one 3D view of them all.
async fn teacher(a: &TeachArgs, dir: &std::path::Path) -> anyhow::Result<()> {
    let students = super::classroom::students_of(dir)?;
    let what = a.what.clone().unwrap_or_else(|| "arm_model".into());
    anyhow::ensure!(
        !is_launch_file(&what),
        "--classroom: give the class's robot (a built-in name or a .urdf/.xacro), not a launch file: the students launch their own arms"
    );
    let robot = Arc::new(Robot::load_with_args(&what, &[])?);
    let controllers = super::launch::builtin_controllers(&robot.name)?;
    let tail = robot.gazebo_ros_control.as_ref().and_then(|g| g.robot_namespace.clone()).unwrap_or_else(|| robot.name.clone());
    let mut connect = a.connect.clone();
    if connect.config.is_none() {
        connect.config = Some(dir.join("teacher.json5"));
    }
    let session = connect.open().await?;
    let arm = arm(&robot, controllers.as_ref())?;
    let mut panels = Vec::new();
    let mut namespaces = Vec::new();
    for s in &students {
        let ns = Namespace::new(&format!("{}/{s}/{tail}", super::classroom::LAB))?;
        namespaces.push(ns.to_string());
        panels.push(Arc::new(braco_teach::Panel::new(&session, ns, arm.clone(), false).await?));
    }
    // One recording of every arm, read by the page's 3D view.
    #[cfg(feature = "logger")]
    let _logger = {
        let ns = Namespace::new(&format!("{}/teacher", super::classroom::LAB))?;
        let node = braco_runtime::Node::new(&session, &ns, "teach_logger", braco_runtime::NodeOptions::default()).await?;
        let sinks = braco_logger::Sinks { serve: Some(a.web.serve()?), ..Default::default() };
        let config = braco_logger::LoggerConfig { sinks, namespaces: namespaces.clone() };
        braco_logger::spawn(node, robot.clone(), config).await.map_err(|e| anyhow::anyhow!("the teacher's logger: {e}"))?
    };
    println!("teach: {} students' arms ({}), read-only", students.len(), namespaces.join(", "));
    let server = start_page(panels, &a.web, cfg!(feature = "logger"), true)?;
    println!("Ctrl-C stops.");
    braco_runtime::shutdown_signal().await;
    println!("stopping");
    drop(server);
    let _ = session.close().await;
    Ok(())
}
