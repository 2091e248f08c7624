//! The teach page of a launch (`braco launch --web`, `braco teach`): its address from the
//! command line, the page's model of the arm and which controller drives which joint, and
//! the server that serves it.

use std::{net::SocketAddr, path::Path, sync::Arc};

use anyhow::Context;

use braco_control::config::ControllerConfig;
use braco_robot::Robot;
use braco_runtime::Namespace;

/// The teach page's address, from the command line.
#[derive(clap::Args, Debug, Clone)]
pub(super) struct WebArgs {
    /// The teach page's port; the 3D view's recording is served on the next one (PORT + 1).
    #[arg(long, default_value_t = braco_teach::DEFAULT_PORT)]
    pub port: u16,
    /// Where the page listens: 127.0.0.1 (this machine only), or 0.0.0.0 or a LAN address (the
    /// lab's other PCs too): then over HTTPS with the classroom's certificates, from the
    /// --config of `braco classroom init --page-host NAME`, and only with the page's token
    /// (which the printed URL carries) or its owner's certificate.
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
    /// The page's token, instead of a new random one at every start (as Jupyter's
    /// `--IdentityProvider.token`): the printed URL carries it.
    #[arg(long, value_name = "VALUE", conflicts_with_all = ["token_file", "no_token"])]
    pub token: Option<String>,
    /// The page's token from a file's first line (kept out of the command line and `ps`).
    #[arg(long, value_name = "FILE", conflicts_with = "no_token")]
    pub token_file: Option<std::path::PathBuf>,
    /// No token: anyone on this machine may drive the arm. Only with the page on 127.0.0.1.
    #[arg(long)]
    pub no_token: bool,
    /// Do not open the page in the desktop's browser (braco opens it, as Jupyter does, when it
    /// runs at a terminal on a desktop with `xdg-open`).
    #[arg(long)]
    pub no_browser: bool,
    /// A host name the page may be opened by besides its address and `localhost` (repeatable;
    /// any other name is refused, which closes DNS rebinding).
    #[arg(long = "host", value_name = "NAME")]
    pub hosts: Vec<String>,
}

impl Default for WebArgs {
    fn default() -> Self {
        WebArgs {
            port: braco_teach::DEFAULT_PORT,
            bind: std::net::Ipv4Addr::LOCALHOST.into(),
            token: None,
            token_file: None,
            no_token: false,
            no_browser: false,
            hosts: Vec::new(),
        }
    }
}

impl WebArgs {
    /// Checks what the page needs before anything starts: its token, and on the lab's network
    /// its certificate, from the Zenoh configuration `config` (see [`WebArgs::identity`]).
    pub(super) fn check(&self, config: Option<&Path>) -> anyhow::Result<()> {
        self.access()?;
        if let (Some(id), Some(path)) = (self.identity(config)?, config) {
            id.check().map_err(|e| anyhow::anyhow!("--bind {}: {}: {e}", self.bind, path.display()))?;
        }
        Ok(())
    }

    /// The page's TLS identity: none on loopback; on any other address, the certificate of
    /// the classroom configuration `config` (`transport/link/tls`), or an error that says how.
    pub(super) fn identity(&self, config: Option<&Path>) -> anyhow::Result<Option<braco_teach::PageIdentity>> {
        if self.bind.is_loopback() {
            return Ok(None);
        }
        let how = "make the classroom with `braco classroom init … --page-host NAME` (NAME: this PC's address or name as the lab reaches it) and start the page with your configuration (`--config alice.json5`), or keep the page on this machine (`--bind 127.0.0.1`, the default)";
        let Some(path) = config else {
            anyhow::bail!(
                "--bind {}: the page would be open to the lab's network, where it is served over HTTPS with the classroom's certificates only; {how}",
                self.bind
            );
        };
        let value = super::classroom::read_config(path)?;
        let tls = &value["transport"]["link"]["tls"];
        let at = |key: &str| format!("{}: transport/link/tls/{key}", path.display());
        let pem = |key: &str| -> anyhow::Result<Option<String>> {
            if let Some(b64) = tls[format!("{key}_base64")].as_str() {
                return super::classroom::pki::unbase64(b64).map(Some).with_context(|| at(&format!("{key}_base64")));
            }
            match tls[key].as_str() {
                Some(file) => {
                    let file = path.parent().unwrap_or(Path::new(".")).join(file);
                    std::fs::read_to_string(&file).map(Some).with_context(|| format!("{}: {}", at(key), file.display()))
                }
                None => Ok(None),
            }
        };
        let (Some(cert_pem), Some(key_pem), Some(ca_pem)) =
            (pem("connect_certificate")?, pem("connect_private_key")?, pem("root_ca_certificate")?)
        else {
            anyhow::bail!(
                "--bind {}: {} holds no certificate of a classroom (transport/link/tls/connect_certificate_base64, …_private_key_base64, root_ca_certificate_base64; a `--plain` classroom has none), and the page on the lab's network is served over HTTPS only; {how}",
                self.bind,
                path.display()
            );
        };
        Ok(Some(braco_teach::PageIdentity { cert_pem, key_pem, ca_pem }))
    }

    /// Who may drive the page: its token (given, from a file, or new), and its host names.
    fn access(&self) -> anyhow::Result<braco_teach::Access> {
        let token = if self.no_token {
            anyhow::ensure!(
                self.bind.is_loopback(),
                "--no-token with --bind {}: every PC that reaches the page could drive the arm; keep the token (the printed URL carries it), or bind 127.0.0.1",
                self.bind
            );
            None
        } else if let Some(file) = &self.token_file {
            let text = std::fs::read_to_string(file).map_err(|e| anyhow::anyhow!("--token-file {}: {e}", file.display()))?;
            let t = text.lines().next().unwrap_or("").trim().to_string();
            anyhow::ensure!(!t.is_empty(), "--token-file {}: its first line is empty; put the token there", file.display());
            Some(t)
        } else {
            Some(self.token.clone().unwrap_or_else(braco_teach::new_token))
        };
        if let Some(t) = &token {
            anyhow::ensure!(
                t.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_'),
                "the page's token has characters a URL or a cookie would change: use letters, digits, `-` and `_`"
            );
        }
        Ok(braco_teach::Access { token, hosts: self.hosts.clone() })
    }

    /// The page's address.
    pub(super) fn page(&self) -> SocketAddr {
        SocketAddr::new(self.bind, self.port)
    }

    /// The port of the recording's gRPC server, for the page's 3D view: the next one.
    fn recording_port(&self) -> anyhow::Result<u16> {
        self.port.checked_add(1).filter(|_| self.port != 0).ok_or_else(|| {
            anyhow::anyhow!("--port {}: the 3D view's recording takes the next port, so give a port below 65535 (and not 0)", self.port)
        })
    }

    /// The recording's gRPC server, checked free: on loopback, wherever the page is, since
    /// the page passes its stream on to the 3D view (with the token, over HTTPS on the lab's
    /// network).
    pub(super) fn recording(&self) -> anyhow::Result<SocketAddr> {
        let port = self.recording_port()?;
        let addr = SocketAddr::new(std::net::Ipv4Addr::LOCALHOST.into(), port);
        // rerun's server reports a port it cannot take only in its own log: ask first.
        std::net::TcpListener::bind(addr).map_err(|e| {
            anyhow::anyhow!(
                "--port {}: the 3D view's recording is served on port {port}, which is taken ({e}); try another --port",
                self.port
            )
        })?;
        Ok(addr)
    }

    /// The web origins that may read the recording straight from its server (on loopback):
    /// the page on this machine. The page's 3D view reads it through the page itself. rerun's
    /// server adds its own (any port of localhost and 127.0.0.1, and rerun.io), which its API
    /// does not take away.
    pub(super) fn page_origins(&self) -> Vec<String> {
        ["127.0.0.1".to_string(), "localhost".to_string()]
            .into_iter()
            .chain(self.hosts.iter().cloned())
            .map(|h| format!("http://{h}:{}", self.port))
            .collect()
    }

    /// The logger's server of the recording, readable by the page.
    #[cfg(feature = "logger")]
    pub(super) fn serve(&self) -> anyhow::Result<braco_logger::Serve> {
        Ok(braco_logger::Serve { addr: self.recording()?, allowed_origins: self.page_origins() })
    }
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

/// What a page is served with, besides its arms.
pub(super) struct PageOptions<'a> {
    pub web: &'a WebArgs,
    /// rerun's web viewer, reading the logger's recording.
    pub with_viewer: bool,
    /// A teacher's page: the classroom's folder (its report is linked from the list).
    pub teacher: Option<&'a Path>,
    /// The Zenoh configuration the launch connects with (a classroom's holds the page's
    /// certificate for the lab's network).
    pub zenoh_config: Option<&'a Path>,
}

/// Serves the page of the arm under `ns` (the launch's), until the returned server drops.
pub(super) async fn serve(
    session: &zenoh::Session,
    ns: &Namespace,
    robot: &Arc<Robot>,
    controllers: Option<&ControllerConfig>,
    options: &PageOptions<'_>,
) -> anyhow::Result<braco_teach::TeachServer> {
    let panel = Arc::new(braco_teach::Panel::new(session, ns.clone(), arm(robot, controllers)?, true).await?);
    start_page(vec![panel], options)
}

/// The page's model of the arm.
pub(super) fn arm(robot: &Arc<Robot>, controllers: Option<&ControllerConfig>) -> anyhow::Result<Arc<braco_teach::Arm>> {
    let drives = controllers.map(drives).unwrap_or_default();
    Ok(Arc::new(braco_teach::Arm::new(robot, &drives).map_err(|e| anyhow::anyhow!("the teach page: {e}"))?))
}

/// Which controller of the YAML drives which joint, as the page sends its commands.
fn drives(c: &ControllerConfig) -> braco_teach::Drives {
    // The first controller of a joint, as the file lists them (by name), drives it.
    let mut position = std::collections::BTreeMap::new();
    for (name, spec) in c.position_controllers() {
        if let Some(joint) = &spec.joint {
            position.entry(joint.clone()).or_insert_with(|| name.to_string());
        }
    }
    braco_teach::Drives {
        position,
        trajectories: c.trajectory_controllers().map(|(name, joints)| (name.to_string(), joints.to_vec())).collect(),
        grippers: c.gripper_controllers().map(|(name, joint)| (name.to_string(), joint.to_string())).collect(),
    }
}

/// Serves `panels` (the first is the page's own arm) and says where.
pub(super) fn start_page(panels: Vec<Arc<braco_teach::Panel>>, o: &PageOptions<'_>) -> anyhow::Result<braco_teach::TeachServer> {
    let web = o.web;
    let config = braco_teach::TeachConfig {
        bind: web.page(),
        panels,
        viewer_files: if o.with_viewer { viewer_files() } else { Vec::new() },
        viewer_grpc_port: if o.with_viewer { Some(web.recording_port()?) } else { None },
        teacher: o.teacher.is_some(),
        report: o.teacher.map(|dir| dir.join("report.html")),
        access: web.access()?,
        tls: web.identity(o.zenoh_config)?,
    };
    let token = config.access.token.clone();
    let server = braco_teach::TeachServer::start(config, tokio::runtime::Handle::current())
        .map_err(|e| anyhow::anyhow!("{}{e}", o.zenoh_config.map(|p| format!("{}: ", p.display())).unwrap_or_default()))?;
    let url = server.url(token.as_deref());
    println!("  teach: the page is at {url}");
    if !web.no_browser {
        open_in_browser(&url);
    }
    if let Some(names) = server.https_names() {
        println!(
            "  teach: HTTPS with the classroom's certificate, for {} (install the classroom's ca.pem in the lab PCs' browsers once); plain HTTP is refused",
            names.join(", ")
        );
    }
    if token.is_none() {
        println!("  teach: no token (--no-token): anyone on this machine can drive the arm from the page");
    }
    Ok(server)
}

/// Opens `url` in the desktop's browser, as Jupyter does: only when braco runs at a terminal
/// (not under a script or a test, whose output is a pipe) on a desktop (`DISPLAY` or
/// `WAYLAND_DISPLAY`) that has `xdg-open`. Whatever fails, the printed URL is still there.
fn open_in_browser(url: &str) {
    use std::io::IsTerminal;
    let desktop = std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some();
    if !desktop || !std::io::stdout().is_terminal() {
        return;
    }
    let spawned = std::process::Command::new("xdg-open")
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    match spawned {
        Ok(mut child) => {
            println!("  teach: opening it in the desktop's browser (--no-browser does not)");
            // Reaped when xdg-open hands the URL over.
            std::thread::spawn(move || child.wait());
        }
        Err(e) => tracing::debug!("teach: no browser opened (xdg-open: {e})"),
    }
}
