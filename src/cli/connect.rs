//! The connection flags every braco command takes.

use std::path::PathBuf;

use braco_runtime::{Mode, SessionConfig};

/// How to join the Zenoh network.
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct ConnectArgs {
    /// Zenoh mode: `peer` (default; finds others by multicast) or `client` (through a router).
    #[arg(long, env = "BRACO_MODE", value_parser = parse_mode)]
    pub mode: Option<Mode>,
    /// Endpoint to connect to, e.g. `tcp/192.168.0.10:7447` (repeatable). A rerun viewer's
    /// address (`rerun+http://HOST:9876/proxy`) goes to the logger instead.
    #[arg(long, short = 'e', env = "BRACO_CONNECT", value_delimiter = ',')]
    pub connect: Vec<String>,
    /// Endpoint to listen on, e.g. `tcp/0.0.0.0:7448` (repeatable).
    #[arg(long, short = 'l', env = "BRACO_LISTEN", value_delimiter = ',')]
    pub listen: Vec<String>,
    /// A Zenoh JSON5 configuration file (else `$ZENOH_CONFIG`, else Zenoh's defaults).
    #[arg(long, short = 'c', env = "BRACO_ZENOH_CONFIG")]
    pub config: Option<PathBuf>,
    /// Do not look for peers by multicast (only the --connect endpoints).
    #[arg(long, env = "BRACO_NO_MULTICAST")]
    pub no_multicast: bool,
}

fn parse_mode(s: &str) -> Result<Mode, braco_msgs::UnknownName> {
    s.parse()
}

impl ConnectArgs {
    /// The runtime's session configuration.
    pub(crate) fn session_config(&self) -> SessionConfig {
        SessionConfig {
            config_file: self.config.clone(),
            mode: self.mode,
            connect: self.connect.iter().filter(|e| !is_viewer_url(e)).cloned().collect(),
            listen: self.listen.clone(),
            no_multicast: self.no_multicast,
        }
    }

    /// The rerun viewer addresses among the `--connect` values.
    pub(crate) fn viewer_urls(&self) -> Vec<String> {
        self.connect.iter().filter(|e| is_viewer_url(e)).cloned().collect()
    }

    /// Opens the session. When it cannot connect, one try of its own says why where it can
    /// ([`super::probe`]: a TLS router behind a plain configuration, another classroom's
    /// certificates, an expired one).
    pub(crate) async fn open(&self) -> anyhow::Result<zenoh::Session> {
        let config = self.session_config();
        match config.open().await {
            Ok(session) => {
                tracing::debug!("zenoh session {} open", session.zid());
                Ok(session)
            }
            Err(braco_runtime::Error::Open { reason, hint }) => {
                let file = self.config.clone().or_else(|| std::env::var_os("ZENOH_CONFIG").map(PathBuf::from));
                let json = file.and_then(|f| super::classroom::read_config(&f).ok());
                let endpoints: Vec<String> = config
                    .to_zenoh()
                    .ok()
                    .and_then(|c| c.get_json("connect/endpoints").ok())
                    .and_then(|e| serde_json::from_str(&e).ok())
                    .unwrap_or_default();
                let hint = super::probe::explain(&endpoints, json.as_ref()).await.unwrap_or(hint);
                Err(braco_runtime::Error::Open { reason, hint }.into())
            }
            Err(e) => Err(e.into()),
        }
    }
}

/// Whether a `--connect` value is a rerun viewer (`rerun://`, `rerun+http://`, `rerun+https://`)
/// rather than a Zenoh endpoint (`tcp/…`).
pub(super) fn is_viewer_url(endpoint: &str) -> bool {
    endpoint.starts_with("rerun://") || endpoint.starts_with("rerun+http://") || endpoint.starts_with("rerun+https://")
}

/// A Zenoh endpoint on a loopback port that is free now (`tcp/127.0.0.1:PORT`): for the
/// processes of one machine only (a launch's supervised nodes, a grading run).
pub(super) fn free_loopback_endpoint() -> std::io::Result<String> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
    Ok(format!("tcp/127.0.0.1:{port}"))
}
