//! The keys of discovery: who is on the network, as Zenoh liveliness tokens (no master).
//! The runtime declares them and lists them (`braco_runtime::graph::snapshot`).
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

use crate::{Namespace, RESERVED_CHUNK};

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
            Entity::Publisher { topic: name, .. } | Entity::Subscriber { topic: name, .. } | Entity::Service { name } => {
                Some(super::name::join(&self.namespace, name))
            }
        }
    }
}

/// The token key of an entity. `node` may be `*`: the pattern of every node's token.
pub fn token_key(ns: &Namespace, node: &str, entity: &Entity) -> String {
    let base = [ns.as_str(), RESERVED_CHUNK, node].join("/");
    match entity {
        Entity::Node => [&base, "node"].join("/"),
        Entity::Publisher { type_name, topic } => [&base, "pub", type_name, topic].join("/"),
        Entity::Subscriber { type_name, topic } => [&base, "sub", type_name, topic].join("/"),
        Entity::Service { name } => [&base, "srv", name].join("/"),
    }
}

/// The selector of every token, or of every token under `namespace`.
pub fn tokens_under(namespace: Option<&str>) -> String {
    match namespace.map(|ns| ns.trim_matches('/')) {
        Some(ns) => [ns, "**", RESERVED_CHUNK, "**"].join("/"),
        None => ["**", RESERVED_CHUNK, "**"].join("/"),
    }
}

/// Parses a token key; `None` for keys that are not braco tokens.
pub fn parse(key: &str) -> Option<GraphEntry> {
    let (namespace, rest) = key.split_once(&["", RESERVED_CHUNK, ""].join("/"))?;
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
        assert_eq!(tokens_under(Some("/lab/")), "lab/**/_braco/**");
    }
}
