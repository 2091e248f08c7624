//! Discovery: who is on the network, through Zenoh liveliness tokens (no master).
//!
//! Every node, publisher, subscriber and service declares a token
//!
//! ```text
//! <namespace>/_braco/<node>/node
//! <namespace>/_braco/<node>/pub/<Type>/<topic>
//! <namespace>/_braco/<node>/sub/<Type>/<topic>
//! <namespace>/_braco/<node>/srv/<service>
//! ```
//!
//! Tokens live under the namespace so that a classroom's access rules (`lab/alice/**`)
//! cover them; `_braco` is reserved and no topic may use it. A token goes away when its
//! owner is dropped or its process dies, so the lists are always current.

use std::time::Duration;

use braco_msgs::RESERVED_CHUNK;
use zenoh::Session;

use crate::{Error, Namespace};

/// What a token stands for.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Entity {
    /// The node itself.
    Node,
    /// A publisher of `type_name` on `topic` (relative to the namespace).
    Publisher {
        /// Message type.
        type_name: String,
        /// Topic, relative to the namespace.
        topic: String,
    },
    /// A subscriber.
    Subscriber {
        /// Message type.
        type_name: String,
        /// Topic, relative to the namespace.
        topic: String,
    },
    /// A service.
    Service {
        /// Service name, relative to the namespace.
        name: String,
    },
}

/// One token, parsed.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub struct GraphEntry {
    /// The node's namespace.
    pub namespace: String,
    /// The node's name.
    pub node: String,
    /// What it is.
    #[serde(flatten)]
    pub entity: Entity,
}

impl GraphEntry {
    /// The full key of the topic or service, if the entry is one.
    pub fn full_key(&self) -> Option<String> {
        match &self.entity {
            Entity::Node => None,
            Entity::Publisher { topic, .. } | Entity::Subscriber { topic, .. } => Some(format!("{}/{topic}", self.namespace)),
            Entity::Service { name } => Some(format!("{}/{name}", self.namespace)),
        }
    }
}

/// The token key of an entity.
pub fn token_key(ns: &Namespace, node: &str, entity: &Entity) -> String {
    let base = format!("{}/{RESERVED_CHUNK}/{node}", ns.as_str());
    match entity {
        Entity::Node => format!("{base}/node"),
        Entity::Publisher { type_name, topic } => format!("{base}/pub/{type_name}/{topic}"),
        Entity::Subscriber { type_name, topic } => format!("{base}/sub/{type_name}/{topic}"),
        Entity::Service { name } => format!("{base}/srv/{name}"),
    }
}

/// Parses a token key; `None` for keys that are not braco tokens.
pub fn parse(key: &str) -> Option<GraphEntry> {
    let (namespace, rest) = key.split_once(&format!("/{RESERVED_CHUNK}/"))?;
    let mut parts = rest.splitn(3, '/');
    let node = parts.next()?.to_string();
    let kind = parts.next()?;
    let tail = parts.next();
    let typed = |tail: Option<&str>| -> Option<(String, String)> {
        let (t, topic) = tail?.split_once('/')?;
        Some((t.to_string(), topic.to_string()))
    };
    let entity = match kind {
        "node" if tail.is_none() => Entity::Node,
        "pub" => typed(tail).map(|(type_name, topic)| Entity::Publisher { type_name, topic })?,
        "sub" => typed(tail).map(|(type_name, topic)| Entity::Subscriber { type_name, topic })?,
        "srv" => Entity::Service { name: tail?.to_string() },
        _ => return None,
    };
    Some(GraphEntry { namespace: namespace.to_string(), node, entity })
}

/// Every braco entity alive now, sorted, optionally only under `namespace`.
pub async fn snapshot(session: &Session, namespace: Option<&str>, timeout: Duration) -> Result<Vec<GraphEntry>, Error> {
    let selector = match namespace {
        Some(ns) => format!("{}/**/{RESERVED_CHUNK}/**", ns.trim_matches('/')),
        None => format!("**/{RESERVED_CHUNK}/**"),
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn token_keys_parse_back_even_with_nested_namespaces_and_topics() {
        let ns = Namespace::new("lab/alice/arm_model").unwrap();
        for entity in [
            Entity::Node,
            Entity::Publisher { type_name: "Float64".into(), topic: "joint1_position_controller/command".into() },
            Entity::Subscriber { type_name: "JointState".into(), topic: "joint_states".into() },
            Entity::Service { name: "sim/reset".into() },
        ] {
            let key = token_key(&ns, "sim", &entity);
            let parsed = parse(&key).unwrap();
            assert_eq!(parsed.namespace, "lab/alice/arm_model");
            assert_eq!(parsed.node, "sim");
            assert_eq!(parsed.entity, entity);
        }
        assert_eq!(parse("arm_model/joint_states"), None);
    }
}
