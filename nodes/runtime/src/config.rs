//! How a process joins the Zenoh network: the flags every braco command shares.

use std::path::PathBuf;

use crate::Error;

/// Zenoh's session modes that a braco process may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Talks directly to other peers, found by multicast scouting on the LAN (the default).
    #[default]
    Peer,
    /// Talks only through a router (`--connect tcp/HOST:7447`): what a classroom uses.
    Client,
    /// Routes for others (`braco router`).
    Router,
}

impl std::str::FromStr for Mode {
    type Err = braco_msgs::UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        braco_msgs::parse_name(s, "mode", "peer, client or router")
    }
}

impl Mode {
    /// The name Zenoh and the command line use.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Peer => "peer",
            Mode::Client => "client",
            Mode::Router => "router",
        }
    }
}

/// A Zenoh configuration built from a JSON5 file (or `ZENOH_CONFIG`), then flags on top.
#[derive(Debug, Clone, Default)]
pub struct SessionConfig {
    /// A Zenoh JSON5 configuration file; else `$ZENOH_CONFIG` if set; else Zenoh's defaults.
    pub config_file: Option<PathBuf>,
    /// Session mode; none keeps the file's (peer by default).
    pub mode: Option<Mode>,
    /// Endpoints to connect to, like `tcp/192.168.1.10:7447`.
    pub connect: Vec<String>,
    /// Endpoints to listen on, like `tcp/0.0.0.0:7447`.
    pub listen: Vec<String>,
    /// Turn multicast scouting off (tests, and classrooms where everything goes through a router).
    pub no_multicast: bool,
}

impl SessionConfig {
    /// A configuration for tests: peer mode, no multicast, listening on a free loopback port
    /// and connecting to `connect`.
    pub fn loopback(connect: &[String]) -> Self {
        SessionConfig {
            mode: Some(Mode::Peer),
            listen: vec!["tcp/127.0.0.1:0".into()],
            connect: connect.to_vec(),
            no_multicast: true,
            ..Default::default()
        }
    }

    /// Builds the Zenoh configuration.
    pub fn to_zenoh(&self) -> Result<zenoh::Config, Error> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| Error::Config(format!("{}: {e}", path.display())))?,
            None if std::env::var_os("ZENOH_CONFIG").is_some() => {
                zenoh::Config::from_env().map_err(|e| Error::Config(format!("$ZENOH_CONFIG: {e}")))?
            }
            None => zenoh::Config::default(),
        };
        let set = |config: &mut zenoh::Config, key: &str, value: String| {
            config.insert_json5(key, &value).map_err(|e| Error::Config(format!("{key} = {value}: {e}")))
        };
        if let Some(mode) = self.mode {
            set(&mut config, "mode", format!("\"{}\"", mode.as_str()))?;
        }
        if !self.connect.is_empty() {
            set(&mut config, "connect/endpoints", json_list(&self.connect))?;
        }
        if !self.listen.is_empty() {
            set(&mut config, "listen/endpoints", json_list(&self.listen))?;
        }
        if self.no_multicast {
            set(&mut config, "scouting/multicast/enabled", "false".into())?;
        }
        Ok(config)
    }

    /// Opens the session. A router that is not there gives an error that says so.
    pub async fn open(&self) -> Result<zenoh::Session, Error> {
        let config = self.to_zenoh()?;
        let user = config.get_json("transport/auth/usrpwd/user").ok().and_then(|u| serde_json::from_str::<String>(&u).ok());
        let endpoints = config.get_json("connect/endpoints").unwrap_or_default();
        zenoh::open(config).await.map_err(|e| Error::Open {
            reason: e.to_string(),
            hint: if let Some(user) = user {
                format!(
                    "the router at {endpoints} refused user `{user}` or is not there: check the password in the configuration file, ask the teacher whether `{user}` is on the roster, and whether `braco router` runs"
                )
            } else if self.connect.is_empty() {
                "check --listen and --config".to_string()
            } else {
                format!(
                    "is a router or peer listening at {}? Start one with `braco router`, or check the address",
                    self.connect.join(", ")
                )
            },
        })
    }
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".into())
}
