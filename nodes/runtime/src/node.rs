//! A node: a name in a namespace, with the session it talks through.

use std::sync::Arc;

use braco_msgs::{services, topics, Format, Log, LogLevel, Message, NameError, Namespace, Service, Topic};
use zenoh::{key_expr::KeyExpr, liveliness::LivelinessToken, Session};

use crate::{graph, params::Params, Error};

/// How a node behaves on the wire.
#[derive(Debug, Clone, Copy, Default)]
pub struct NodeOptions {
    /// What its publishers send: postcard (default) or JSON.
    pub format: Format,
}

impl NodeOptions {
    /// Options from the environment: `BRACO_FORMAT=json` makes publishers send JSON.
    pub fn from_env() -> Result<Self, Error> {
        let format = match std::env::var("BRACO_FORMAT") {
            Ok(v) => v.parse().map_err(|e: braco_msgs::UnknownName| Error::Env { var: "BRACO_FORMAT", reason: e.to_string() })?,
            Err(_) => Format::Postcard,
        };
        Ok(NodeOptions { format })
    }
}

pub(crate) struct NodeInner {
    pub(crate) session: Session,
    pub(crate) namespace: Namespace,
    pub(crate) name: String,
    pub(crate) options: NodeOptions,
    pub(crate) params: Arc<Params>,
    rosout: zenoh::pubsub::Publisher<'static>,
    _token: LivelinessToken,
    _params_task: tokio::task::JoinHandle<()>,
}

impl Drop for NodeInner {
    fn drop(&mut self) {
        self._params_task.abort();
    }
}

/// A node: cheap to clone, shared by the tasks that make it up.
#[derive(Clone)]
pub struct Node {
    pub(crate) inner: Arc<NodeInner>,
}

impl std::fmt::Debug for Node {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Node").finish_non_exhaustive()
    }
}

impl Node {
    /// Joins the network as `<namespace>/<name>`: declares its liveliness token (so that
    /// `braco node list` sees it) and its parameter service `<namespace>/<name>/params`.
    pub async fn new(session: &Session, namespace: &Namespace, name: &str, options: NodeOptions) -> Result<Node, Error> {
        braco_msgs::validate_name(name)?;
        if name.contains('/') {
            return Err(NameError { name: name.into(), reason: "a node name is a single chunk (no `/`)" }.into());
        }
        let token_key = graph::token_key(namespace, name, &graph::Entity::Node);
        let token = session.liveliness().declare_token(token_key.clone()).await.map_err(|e| Error::zenoh(&token_key, e))?;
        let rosout_key = topics::ROSOUT.key(namespace);
        let rosout = session
            .declare_publisher(rosout_key.clone())
            .encoding(options.format.encoding(Log::TYPE))
            .await
            .map_err(|e| Error::zenoh(&rosout_key, e))?;
        let params = Arc::new(Params::default());
        let params_key = services::params(name)?.key(namespace);
        let params_task = crate::params::serve(session, &params_key, params.clone()).await?;
        Ok(Node {
            inner: Arc::new(NodeInner {
                session: session.clone(),
                namespace: namespace.clone(),
                name: name.to_string(),
                options,
                params,
                rosout,
                _token: token,
                _params_task: params_task,
            }),
        })
    }

    /// The node's name.
    pub fn name(&self) -> &str {
        &self.inner.name
    }

    /// The node's namespace.
    pub fn namespace(&self) -> &Namespace {
        &self.inner.namespace
    }

    /// The session it talks through.
    pub fn session(&self) -> &Session {
        &self.inner.session
    }

    /// What its publishers send.
    pub fn format(&self) -> Format {
        self.inner.options.format
    }

    /// The full key of a topic in this node's namespace.
    pub fn topic_key<T: Message>(&self, topic: &Topic<T>) -> Result<KeyExpr<'static>, Error> {
        key_expr(topic.key(&self.inner.namespace))
    }

    /// The full key of a service in this node's namespace.
    pub fn service_key<Req: Message, Resp: Message>(&self, service: &Service<Req, Resp>) -> Result<KeyExpr<'static>, Error> {
        key_expr(service.key(&self.inner.namespace))
    }

    /// Logs a line and publishes it on `rosout`.
    pub async fn log(&self, level: LogLevel, key: &str, msg: &str) {
        match level {
            LogLevel::Debug => tracing::debug!(node = %self.inner.name, key, "{msg}"),
            LogLevel::Info => tracing::info!(node = %self.inner.name, key, "{msg}"),
            LogLevel::Warn => tracing::warn!(node = %self.inner.name, key, "{msg}"),
            LogLevel::Error => tracing::error!(node = %self.inner.name, key, "{msg}"),
        }
        let line = Log { stamp: 0.0, level, node: self.inner.name.clone(), key: key.into(), msg: msg.into() };
        if let Err(e) = self.inner.rosout.put(line.encode(self.inner.options.format)).await {
            tracing::warn!("could not publish on rosout: {e}");
        }
    }

    /// Reports input that was dropped (a payload that did not decode, a bad value): a
    /// warning in the log and on `rosout`. The node goes on.
    pub async fn report_bad_input(&self, key: &str, problem: &(dyn std::fmt::Display + Sync)) {
        self.log(LogLevel::Warn, key, &format!("dropped a message on `{key}`: {problem}")).await;
    }

    pub(crate) fn token(&self, entity: &graph::Entity) -> String {
        graph::token_key(&self.inner.namespace, &self.inner.name, entity)
    }
}

/// Validates a full key.
pub(crate) fn key_expr(key: String) -> Result<KeyExpr<'static>, Error> {
    KeyExpr::try_from(key.clone()).map_err(|e| Error::zenoh(key, e))
}
