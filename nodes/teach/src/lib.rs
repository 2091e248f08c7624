//! The teach panel: a web page, served by braco itself, that drives and watches an arm.
//!
//! What the teach panels of the Robotics Toolbox and of MATLAB's interactive rigid-body tree
//! are to a course, in any browser of the lab, with no GPU and nothing to install: a slider
//! and a field per joint, "home", a Cartesian target whose IK branches are listed with their
//! FK check, the gripper, the emergency stop, and live numbers (joints in rad and degrees,
//! the tip pose, the DH table, the manipulability, the last result). The 3D view is rerun's
//! web viewer, of the SDK's version, reading the logger's recording over gRPC.
//!
//! Everything the page does goes through the Zenoh keys a Python script uses
//! ([`panel`] lists them), so a script and the page drive the same arm side by side.
//!
//! - [`arm`]: what the page may ask, checked against the robot model (plain functions);
//! - [`panel`]: one arm's Zenoh side: what it hears, what it sends;
//! - [`http`]: the page's files, the viewer's, the JSON API, and the recording passed on to
//!   the 3D view;
//! - [`access`]: who may drive it (a token, same-origin actions, the server's own names);
//! - [`tls`]: HTTPS with the classroom's certificates, for a page on the lab's network.
//!
//! The page is plain HTML, CSS and JavaScript in this crate's `assets/` (no build step, no
//! CDN: lab networks are often offline). The HTTP server is hyper (HTTP/1.1, already in the
//! build under rerun's gRPC server), on the launch's tokio runtime, with every request
//! bounded in time and size ([`http`] says how); the page polls its state (see [`http`] for
//! why).

pub mod access;
pub mod arm;
pub mod http;
pub mod panel;
pub mod tls;

use std::{collections::BTreeMap, net::SocketAddr, sync::Arc};

pub use access::{new_token, Access};
pub use arm::{Arm, Drives, Refused};
pub use http::StaticFile;
pub use panel::{Panel, PanelError, Snapshot};
pub use tls::{PageIdentity, TlsError};

/// The default port of the page (`braco teach --port`).
pub const DEFAULT_PORT: u16 = 8080;

/// What the server serves.
pub struct TeachConfig {
    /// Where the page listens.
    pub bind: SocketAddr,
    /// The arms, by namespace; the first is the page's own.
    pub panels: Vec<Arc<Panel>>,
    /// rerun's web viewer, served under `/viewer/` (empty: the page shows no 3D view).
    pub viewer_files: Vec<StaticFile>,
    /// The port of the recording's gRPC server the viewer reads.
    pub viewer_grpc_port: Option<u16>,
    /// A teacher's server: its index lists the arms, each opened read-only.
    pub teacher: bool,
    /// Who may drive it: the token, the host names (see [`access`]).
    pub access: Access,
    /// A teacher's server: the class's report page (`braco grade report DIR` writes it),
    /// served to the token's holder at `GET /api/report` and linked from the list of arms.
    pub report: Option<std::path::PathBuf>,
    /// HTTPS with this identity (a page on the lab's network, see [`tls`]); none: plain HTTP.
    pub tls: Option<PageIdentity>,
}

impl std::fmt::Debug for TeachConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TeachConfig").finish_non_exhaustive()
    }
}

/// Why the page cannot be served.
#[derive(Debug, thiserror::Error)]
pub enum TeachError {
    /// The port is taken, or the address is not this machine's.
    #[error("cannot serve the teach page on {addr}: {reason} (another program on that port? try --port {alt})")]
    Bind {
        /// As asked.
        addr: SocketAddr,
        /// The OS's words.
        reason: String,
        /// A port to try instead.
        alt: u16,
    },
    /// No arm to serve.
    #[error("the teach page has no arm to show")]
    NoArm,
    /// The identity given cannot serve HTTPS.
    #[error(transparent)]
    Tls(#[from] TlsError),
}

/// The running server; dropping it stops it.
pub struct TeachServer {
    /// Tells the accept loop and every connection to end.
    stop: tokio::sync::watch::Sender<bool>,
    addr: SocketAddr,
    /// Over HTTPS: the host names and addresses its certificate carries.
    https_names: Option<Vec<String>>,
}

impl std::fmt::Debug for TeachServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TeachServer").field("addr", &self.addr).finish_non_exhaustive()
    }
}

impl TeachServer {
    /// Starts serving on `runtime`: each connection a task of its own, at most
    /// [`http::MAX_CONNECTIONS`] at once.
    pub fn start(config: TeachConfig, runtime: tokio::runtime::Handle) -> Result<TeachServer, TeachError> {
        let default = config.panels.first().ok_or(TeachError::NoArm)?.namespace().to_string();
        let tls = config.tls.as_ref().map(tls::Tls::new).transpose()?.map(Arc::new);
        let bind_error =
            |e: std::io::Error| TeachError::Bind { addr: config.bind, reason: e.to_string(), alt: config.bind.port().wrapping_add(10) };
        // Bound here, so that a taken port is said before the launch goes on.
        let listener = std::net::TcpListener::bind(config.bind).map_err(bind_error)?;
        listener.set_nonblocking(true).map_err(bind_error)?;
        let addr = listener.local_addr().unwrap_or(config.bind);
        let mut files: BTreeMap<String, StaticFile> = http::Site::page_files().into_iter().map(|f| (f.path.clone(), f)).collect();
        for f in config.viewer_files {
            files.insert(format!("viewer/{}", f.path), f);
        }
        let boot = format!("{:x}", std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos()));
        let site = Arc::new(http::Site {
            panels: config.panels.iter().map(|p| (p.namespace().to_string(), p.clone())).collect(),
            default,
            files,
            viewer_grpc_port: config.viewer_grpc_port,
            boot,
            teacher: config.teacher,
            report: config.report,
            access: config.access,
            bind: addr,
            https: tls.as_ref().map(|t| format!("https://{}:{}/", url_host(&t.names, addr), addr.port())),
            owner: tls.as_ref().map(|t| t.owner.clone()),
        });
        let https_names = tls.as_ref().map(|t| t.names.clone());
        let listener = {
            let _guard = runtime.enter();
            tokio::net::TcpListener::from_std(listener).map_err(bind_error)?
        };
        let (stop, stopped) = tokio::sync::watch::channel(false);
        runtime.spawn(http::serve(listener, site, tls, stopped));
        Ok(TeachServer { stop, addr, https_names })
    }

    /// Where it listens.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address to open, with `token`: `https://NAME:PORT/?token=…` over HTTPS
    /// (NAME its bind address where its certificate names it, else the certificate's first
    /// name that is not a wildcard), `http://ADDR:PORT/?token=…` otherwise.
    pub fn url(&self, token: Option<&str>) -> String {
        let query = token.map(|t| format!("?token={t}")).unwrap_or_default();
        match &self.https_names {
            Some(names) => format!("https://{}:{}/{query}", url_host(names, self.addr), self.addr.port()),
            None if self.addr.ip().is_unspecified() => format!("http://127.0.0.1:{}/{query}", self.addr.port()),
            None => format!("http://{}/{query}", self.addr),
        }
    }

    /// Over HTTPS, the names its certificate carries (the page opens by any of them).
    pub fn https_names(&self) -> Option<&[String]> {
        self.https_names.as_deref()
    }
}

/// The host of an HTTPS page's URL: its bind address where its certificate names it, else
/// the certificate's first name that is not a wildcard (`*.lab` names no one PC).
fn url_host(names: &[String], addr: SocketAddr) -> String {
    let ip = addr.ip().to_string();
    let host = if names.contains(&ip) { Some(ip.clone()) } else { names.iter().find(|n| !n.starts_with('*')).cloned() };
    match host {
        Some(h) if h.contains(':') => format!("[{h}]"),
        Some(h) => h,
        None => names.first().cloned().unwrap_or(ip),
    }
}

impl Drop for TeachServer {
    fn drop(&mut self) {
        // The accept loop and every connection end (a connection mid-answer finishes it).
        self.stop.send_replace(true);
    }
}
