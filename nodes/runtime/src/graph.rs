//! Discovery: who is on the network, through Zenoh liveliness tokens (no master). The
//! token keys and their parsing are part of the wire contract, in [`braco_msgs::graph`].

use std::time::Duration;

pub use braco_msgs::graph::{parse, token_key, tokens_under, Entity, GraphEntry};
use zenoh::Session;

use crate::Error;

/// Every braco entity alive now, sorted, optionally only under `namespace`.
pub async fn snapshot(session: &Session, namespace: Option<&str>, timeout: Duration) -> Result<Vec<GraphEntry>, Error> {
    let selector = tokens_under(namespace);
    let replies = session.liveliness().get(selector.clone()).timeout(timeout).await.map_err(|e| Error::zenoh(&selector, e))?;
    let mut out = Vec::new();
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            if let Some(entry) = parse(sample.key_expr().as_str()) {
                out.push(entry);
            }
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// Checks a full key typed by a user (no wildcards where one key is needed).
pub fn validate_full_key(key: &str) -> Result<(), Error> {
    braco_msgs::validate_name(key)?;
    Ok(())
}

/// Keeps [`watch_nodes`] going; dropping it stops the calls.
pub struct NodeWatch {
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl std::fmt::Debug for NodeWatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NodeWatch").finish_non_exhaustive()
    }
}

/// Calls `on_change(node, alive)` for every node under `namespace` that is alive now (their
/// tokens replayed) and each time one joins (`true`) or leaves (`false`).
pub async fn watch_nodes<F>(session: &Session, namespace: &crate::Namespace, on_change: F) -> Result<NodeWatch, Error>
where
    F: Fn(String, bool) + Send + Sync + 'static,
{
    let key = token_key(namespace, "*", &Entity::Node);
    let subscriber = session
        .liveliness()
        .declare_subscriber(key.clone())
        .history(true)
        .callback(move |s| {
            if let Some(entry) = parse(s.key_expr().as_str()).filter(|e| e.entity == Entity::Node) {
                on_change(entry.node, s.kind() == zenoh::sample::SampleKind::Put);
            }
        })
        .await
        .map_err(|e| Error::zenoh(&key, e))?;
    Ok(NodeWatch { _subscriber: subscriber })
}
