//! Where a recording goes: a viewer on this machine (`--spawn`), a viewer elsewhere
//! (`--connect rerun+http://HOST:9876/proxy`, the teacher's screen), a file (`--save`),
//! or several at once.
//!
//! A viewer may not be there yet, or may go away. rerun's own gRPC sink retries until it
//! first connects, but it blocks the logger's thread while its 100-message buffer is full,
//! and it never reconnects after a disconnection. [`ViewerSink`] wraps it: it drops data
//! while no viewer listens (so the node never stalls), reconnects after a disconnection,
//! replays the recording's header and the layout on every new connection, and raises a
//! flag so that the node logs the robot's static parts (meshes) again.

use std::{
    path::PathBuf,
    sync::{
        atomic::{AtomicBool, AtomicU64, Ordering},
        Arc,
    },
    time::{Duration, Instant},
};

use parking_lot::Mutex;
use rerun::{
    external::re_log_types::LogMsg,
    log::ChunkBatcherConfig,
    sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError},
    RecordingStream, RecordingStreamBuilder,
};

/// The viewer's default address (rerun's own default).
pub const DEFAULT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// How to install the viewer that matches this SDK.
pub const INSTALL_HINT: &str =
    "install the viewer with `pip install rerun-sdk==0.36.3` (it puts `rerun` on PATH), then start it with `rerun`";

/// Where the recording goes; at least one must be set.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sinks {
    /// Start a viewer on this machine (the `rerun` program on PATH).
    pub spawn: bool,
    /// A viewer's gRPC address: `rerun+http://HOST:9876/proxy`.
    pub connect: Option<String>,
    /// An .rrd file, complete once the node stops.
    pub save: Option<PathBuf>,
    /// Serve the recording over gRPC here, for viewers that connect to it (the web viewer of
    /// `braco teach`): `rerun+http://ADDR/proxy`. The server keeps the history (up to
    /// [`SERVE_HISTORY`]), so a viewer that connects late, or reloads, gets the whole run.
    pub serve: Option<Serve>,
}

/// A gRPC server of the recording (rerun's own proxy server).
#[derive(Debug, Clone, PartialEq)]
pub struct Serve {
    /// Where it listens.
    pub addr: std::net::SocketAddr,
    /// Web pages (origins, `*` a wildcard) allowed to read it besides `localhost` and
    /// `127.0.0.1`: a page served to a lab PC is read from this machine's LAN address.
    pub allowed_origins: Vec<String>,
}

/// How much of the recording a [`Serve`] server keeps for viewers that connect later; beyond
/// it, the oldest data goes first (the robot's meshes, logged once, are kept longest).
pub const SERVE_HISTORY: u64 = 256 * 1024 * 1024;

/// Why a recording could not start.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No sink was given.
    #[error("the logger has nowhere to send the recording: give --spawn, --connect rerun+http://HOST:9876/proxy or --save FILE.rrd")]
    NoSink,
    /// The viewer address does not parse.
    #[error("--connect `{url}` is not a rerun viewer address ({reason}); it looks like rerun+http://HOST:9876/proxy")]
    BadUrl {
        /// As given.
        url: String,
        /// rerun's message.
        reason: String,
    },
    /// The file cannot be created.
    #[error("--save {}: {reason}", path.display())]
    Save {
        /// As given.
        path: PathBuf,
        /// The OS's or rerun's message.
        reason: String,
    },
    /// rerun refused to start the recording.
    #[error("rerun: {0}")]
    Rerun(String),
}

/// An open recording and its links to viewers.
#[derive(Clone)]
pub struct Recording {
    /// The stream to log to.
    pub rec: RecordingStream,
    viewers: Vec<Arc<ViewerSink>>,
}

impl std::fmt::Debug for Recording {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recording").finish_non_exhaustive()
    }
}

impl Recording {
    /// Opens a recording named `name` that goes to every sink in `sinks`.
    pub fn open(sinks: &Sinks, name: &str) -> Result<Recording, ViewerError> {
        if !sinks.spawn && sinks.connect.is_none() && sinks.save.is_none() && sinks.serve.is_none() {
            return Err(ViewerError::NoSink);
        }
        // No batcher setting here: rerun picks it from the sinks (small batches for a viewer,
        // 200 ms batches when there is a file, which keeps it ~10× smaller).
        let rec = RecordingStreamBuilder::new(crate::APPLICATION_ID)
            .recording_name(name)
            .buffered()
            .map_err(|e| ViewerError::Rerun(e.to_string()))?;
        let mut out: Vec<Box<dyn LogSink>> = Vec::new();
        let mut viewers = Vec::new();
        if let Some(path) = &sinks.save {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                if !dir.is_dir() {
                    return Err(ViewerError::Save { path: path.clone(), reason: format!("the folder {} does not exist", dir.display()) });
                }
            }
            let file =
                rerun::sink::FileSink::new(path.clone()).map_err(|e| ViewerError::Save { path: path.clone(), reason: e.to_string() })?;
            out.push(Box::new(file));
        }
        if let Some(url) = &sinks.connect {
            let v = Arc::new(ViewerSink::new(url, false)?);
            viewers.push(v.clone());
            out.push(Box::new(SharedSink(v)));
        }
        if let Some(serve) = &sinks.serve {
            let options = rerun::ServerOptions {
                playback_behavior: rerun::PlaybackBehavior::OldestFirst,
                memory_limit: rerun::MemoryLimit::from_bytes(SERVE_HISTORY),
                cors_allowed_origins: serve.allowed_origins.clone(),
            };
            let server = rerun::grpc_server::GrpcServerSink::new(&serve.addr.ip().to_string(), serve.addr.port(), options)
                .map_err(|e| ViewerError::Rerun(format!("serving the recording on {}: {e}", serve.addr)))?;
            out.push(Box::new(server));
        }
        if sinks.spawn {
            let v = Arc::new(ViewerSink::new(DEFAULT_URL, true)?);
            viewers.push(v.clone());
            out.push(Box::new(SharedSink(v)));
        }
        rec.set_sinks(out);
        Ok(Recording { rec, viewers })
    }

    /// True once after any viewer (re)connected: the caller logs its static data again.
    pub fn take_reconnected(&self) -> bool {
        self.viewers.iter().fold(false, |any, v| v.reconnected.swap(false, Ordering::AcqRel) | any)
    }

    /// Lets each viewer link retry what failed (a spawn, a connection). Call it about once a second.
    pub fn poll(&self) {
        for v in &self.viewers {
            v.poll();
        }
    }

    /// How many messages were dropped because no viewer listened, per viewer address.
    pub fn dropped(&self) -> Vec<(String, u64)> {
        self.viewers.iter().map(|v| (v.url.clone(), v.dropped.load(Ordering::Relaxed))).collect()
    }

    /// Sends everything logged so far and closes the file (complete, with its footer,
    /// when this returns); viewers stay connected.
    pub fn finish(&self) {
        if let Err(e) = self.rec.flush_with_timeout(Duration::from_secs(5)) {
            tracing::warn!("logger: flushing the recording: {e}");
        }
        self.rec.finalize_deferred_sinks();
    }
}

/// A viewer link: rerun's gRPC sink, retried, never blocking.
pub struct ViewerSink {
    url: String,
    uri: rerun::external::re_uri::ProxyUri,
    /// Start the viewer program ourselves (`--spawn`).
    spawn: bool,
    inner: Mutex<Option<GrpcSink>>,
    /// The recording's and the layout's header messages, replayed on each new connection.
    preamble: Mutex<Vec<LogMsg>>,
    /// Whether the inner sink was connected at the last send.
    connected: AtomicBool,
    reconnected: AtomicBool,
    dropped: AtomicU64,
    last_attempt: Mutex<Option<Instant>>,
    said_missing: AtomicBool,
}

impl std::fmt::Debug for ViewerSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewerSink").finish_non_exhaustive()
    }
}

/// How long a connection may take before the logger says the viewer is not there.
const NOT_THERE_AFTER: Duration = Duration::from_secs(2);

/// Seconds between two attempts to start a missing viewer program.
const RESPAWN_INTERVAL: Duration = Duration::from_secs(10);

impl ViewerSink {
    fn new(url: &str, spawn: bool) -> Result<ViewerSink, ViewerError> {
        let uri: rerun::external::re_uri::ProxyUri =
            url.parse().map_err(|e: rerun::external::re_uri::Error| ViewerError::BadUrl { url: url.to_string(), reason: e.to_string() })?;
        let sink = ViewerSink {
            url: url.to_string(),
            uri,
            spawn,
            inner: Mutex::new(None),
            preamble: Mutex::new(Vec::new()),
            connected: AtomicBool::new(false),
            reconnected: AtomicBool::new(false),
            dropped: AtomicU64::new(0),
            last_attempt: Mutex::new(None),
            said_missing: AtomicBool::new(false),
        };
        sink.poll();
        Ok(sink)
    }

    /// Starts the viewer (with `--spawn`) and the gRPC client when there is none, or after
    /// a disconnection.
    fn poll(&self) {
        let mut inner = self.inner.lock();
        let status = inner.as_ref().map(|s| s.status());
        if let Some(GrpcSinkConnectionState::Connecting { started }) = status {
            if started.elapsed() > NOT_THERE_AFTER && !self.said_missing.swap(true, Ordering::AcqRel) {
                tracing::warn!(
                    "logger: no rerun viewer at {} yet; going on, and connecting as soon as one listens ({INSTALL_HINT})",
                    self.url
                );
            }
        }
        let alive = status.is_some_and(|s| !matches!(s, GrpcSinkConnectionState::Disconnected(_)));
        if alive {
            return;
        }
        let mut last = self.last_attempt.lock();
        if self.spawn && last.is_some_and(|t| t.elapsed() < RESPAWN_INTERVAL) {
            return;
        }
        *last = Some(Instant::now());
        if self.spawn {
            let opts = rerun::SpawnOptions { hide_welcome_screen: true, ..Default::default() };
            if let Err(e) = rerun::spawn(&opts) {
                if !self.said_missing.swap(true, Ordering::AcqRel) {
                    let first = e.to_string();
                    let first = first.lines().next().unwrap_or("").trim();
                    tracing::warn!(
                        "logger: cannot start the rerun viewer ({first}); {INSTALL_HINT}. Going on; retrying every {} s",
                        RESPAWN_INTERVAL.as_secs()
                    );
                }
                return;
            }
            if self.said_missing.swap(false, Ordering::AcqRel) {
                tracing::info!("logger: the rerun viewer started");
            }
        }
        if inner.is_some() {
            tracing::warn!("logger: the viewer at {} went away; reconnecting", self.url);
        }
        self.connected.store(false, Ordering::Release);
        *inner = Some(GrpcSink::new(self.uri.clone()));
    }
}

impl LogSink for ViewerSink {
    fn send(&self, msg: LogMsg) {
        let is_header = matches!(msg, LogMsg::SetStoreInfo(_) | LogMsg::BlueprintActivationCommand(_)) || msg.store_id().is_blueprint();
        if is_header {
            self.preamble.lock().push(msg.clone());
        }
        let inner = self.inner.lock();
        let Some(sink) = inner.as_ref() else {
            self.dropped.fetch_add(1, Ordering::Relaxed);
            return;
        };
        if !matches!(sink.status(), GrpcSinkConnectionState::Connected) {
            if self.connected.swap(false, Ordering::AcqRel) {
                tracing::warn!("logger: lost the viewer at {}", self.url);
            }
            self.dropped.fetch_add(1, Ordering::Relaxed);
            return;
        }
        if !self.connected.swap(true, Ordering::AcqRel) {
            self.said_missing.store(false, Ordering::Release);
            tracing::info!("logger: connected to the viewer at {}", self.url);
            for m in self.preamble.lock().iter() {
                sink.send(m.clone());
            }
            self.reconnected.store(true, Ordering::Release);
            if is_header {
                return;
            }
        }
        sink.send(msg);
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        match self.inner.lock().as_ref() {
            Some(sink) if matches!(sink.status(), GrpcSinkConnectionState::Connected) => sink.flush_blocking(timeout),
            _ => Ok(()),
        }
    }

    fn default_batcher_config(&self) -> ChunkBatcherConfig {
        ChunkBatcherConfig::LOW_LATENCY
    }
}

/// Lets the recording own a sink that [`Recording`] also watches.
struct SharedSink(Arc<ViewerSink>);

impl LogSink for SharedSink {
    fn send(&self, msg: LogMsg) {
        self.0.send(msg)
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        self.0.flush_blocking(timeout)
    }

    fn default_batcher_config(&self) -> ChunkBatcherConfig {
        self.0.default_batcher_config()
    }
}
