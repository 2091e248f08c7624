//! Typed topic and service names, relative to a namespace, and the one place where a full
//! key is built from them.
//!
//! Every key braco uses is a [`Topic`] or a [`Service`] (a relative name with its types)
//! resolved against a [`Namespace`] by [`Topic::key`] / [`Service::key`], or one of the
//! patterns built here ([`Namespace::everything`], [`Topic::anywhere`],
//! [`Topic::anywhere_under`]). No other crate formats a key: a test of the workspace
//! (`tests/keys_are_declared_in_msgs.rs`) fails if one does.
//!
//! ```
//! use braco_msgs::{topics, Namespace};
//! let ns = Namespace::new("lab/alice/arm_model").unwrap();
//! assert_eq!(topics::JOINT_STATES.key(&ns), "lab/alice/arm_model/joint_states");
//! assert_eq!(topics::FK_RESULT.anywhere(), "**/fk/result");
//! assert_eq!(ns.root().as_str(), "lab");
//! ```

use std::{borrow::Cow, marker::PhantomData};

use crate::Message;

/// A topic or service name that is not a valid relative key.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{name}` is not a valid name: {reason}")]
pub struct NameError {
    /// The name as given.
    pub name: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

/// The chunk that marks braco's discovery tokens; no topic may use it.
pub const RESERVED_CHUNK: &str = "_braco";

/// Checks a relative name: chunks separated by `/`, none empty, no wildcards or
/// Zenoh-reserved characters, no leading or trailing `/`, not the reserved `_braco`.
pub fn validate(name: &str) -> Result<(), NameError> {
    let bad = |reason| Err(NameError { name: name.to_string(), reason });
    if name.is_empty() {
        return bad("it is empty");
    }
    for chunk in name.split('/') {
        if chunk.is_empty() {
            return bad("it has an empty chunk (leading, trailing or double `/`)");
        }
        if chunk.contains(['*', '$', '?', '#', ' ']) {
            return bad("it contains one of `* $ ? #` or a space");
        }
        if chunk.starts_with('@') {
            return bad("a chunk starts with `@`, which Zenoh reserves");
        }
        if chunk == RESERVED_CHUNK {
            return bad("`_braco` is reserved for discovery");
        }
    }
    Ok(())
}

/// A robot's namespace, the prefix of every key: `arm_model`, or `lab/alice/arm_model` in
/// a classroom. Validated: chunks separated by `/`, no wildcards.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Namespace(String);

impl Namespace {
    /// Validates a namespace. A ROS-style leading `/` (and a trailing one) is dropped.
    pub fn new(ns: &str) -> Result<Self, NameError> {
        let ns = ns.trim_start_matches('/').trim_end_matches('/');
        validate(ns)?;
        Ok(Namespace(ns.to_string()))
    }

    /// A namespace known valid where it is written (`lab`, `lab/teacher`): not checked.
    pub(crate) fn known(ns: &str) -> Self {
        debug_assert!(validate(ns).is_ok(), "{ns:?} is not a valid namespace");
        Namespace(ns.to_string())
    }

    /// `<prefix>/<self>`: a classroom puts each student's robots under `lab/<student>`.
    pub fn prefixed(&self, prefix: &str) -> Result<Self, NameError> {
        let prefix = prefix.trim_matches('/');
        if prefix.is_empty() {
            return Ok(self.clone());
        }
        Namespace::new(&join(prefix, &self.0))
    }

    /// `<self>/<child>`: a namespace inside this one (`lab` → `lab/alice`).
    pub fn child(&self, child: &str) -> Result<Self, NameError> {
        Namespace::new(&join(&self.0, child.trim_matches('/')))
    }

    /// The first chunk: `lab` for `lab/alice/arm_model`, the namespace itself for
    /// `arm_model`. A classroom's shared keys (its emergency stop) live under it.
    pub fn root(&self) -> Namespace {
        Namespace(self.0.split('/').next().unwrap_or(&self.0).to_string())
    }

    /// The namespace as a key prefix.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// `<self>/**`: every key under the namespace (a recorder's, a logger's subscription).
    pub fn everything(&self) -> String {
        join(&self.0, "**")
    }

    /// The part of a full key after this namespace, `None` for a key outside it:
    /// `arm_model/fk/goal` → `fk/goal`.
    pub fn relative<'k>(&self, key: &'k str) -> Option<&'k str> {
        key.strip_prefix(self.0.as_str())?.strip_prefix('/')
    }

    /// `<self>/<name>` for a name that arrives as data (a topic of a foreign bag, a key a
    /// user typed), validated. Known topics use [`Topic::key`].
    pub fn join_name(&self, name: &str) -> Result<String, NameError> {
        let name = name.trim_matches('/');
        validate(name)?;
        Ok(join(&self.0, name))
    }
}

impl std::fmt::Display for Namespace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The one function that puts a key together: `<prefix>/<relative>`.
pub(crate) fn join(prefix: &str, relative: &str) -> String {
    let mut key = String::with_capacity(prefix.len() + 1 + relative.len());
    key.push_str(prefix);
    key.push('/');
    key.push_str(relative);
    key
}

/// A topic: a name relative to a namespace, paired with its message type, so that a node
/// cannot publish a `JointState` on an effort key.
#[derive(Debug)]
pub struct Topic<T> {
    name: Cow<'static, str>,
    _type: PhantomData<fn() -> T>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        Topic { name: self.name.clone(), _type: PhantomData }
    }
}

impl<T: Message> Topic<T> {
    /// A topic with a fixed name. Only for names known valid at compile time.
    pub const fn fixed(name: &'static str) -> Self {
        Topic { name: Cow::Borrowed(name), _type: PhantomData }
    }

    /// A topic with a name given at run time (for example from a launch file).
    pub fn new(name: impl Into<String>) -> Result<Self, NameError> {
        let name = name.into();
        validate(&name)?;
        Ok(Topic { name: Cow::Owned(name), _type: PhantomData })
    }

    /// `<parent>/<leaf>`, for example a controller's `command`.
    pub fn under(parent: &str, leaf: &str) -> Result<Self, NameError> {
        validate(parent)?;
        validate(leaf)?;
        Ok(Topic { name: Cow::Owned(join(parent, leaf)), _type: PhantomData })
    }

    /// The name, relative to the namespace.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The message type's name.
    pub fn type_name(&self) -> &'static str {
        T::TYPE
    }

    /// The full key of this topic in `ns`.
    pub fn key(&self, ns: &Namespace) -> String {
        join(ns.as_str(), &self.name)
    }

    /// `**/<name>`: this topic in every namespace (the grader hears a result on any key, to
    /// report a node that answers in the wrong namespace).
    pub fn anywhere(&self) -> String {
        join("**", &self.name)
    }

    /// `<ns>/**/<name>`: this topic in every namespace under `ns` (a classroom's student).
    pub fn anywhere_under(&self, ns: &Namespace) -> String {
        join(&ns.everything(), &self.name)
    }
}

/// A service: a name relative to a namespace, with its request and response types.
#[derive(Debug)]
pub struct Service<Req, Resp> {
    name: Cow<'static, str>,
    _types: PhantomData<fn(Req) -> Resp>,
}

impl<Req, Resp> Clone for Service<Req, Resp> {
    fn clone(&self) -> Self {
        Service { name: self.name.clone(), _types: PhantomData }
    }
}

/// The types of a service are phantom: a service of JSON values (a node's parameters) is
/// declared like one of messages.
impl<Req, Resp> Service<Req, Resp> {
    /// A service with a fixed name, known valid at compile time.
    pub const fn fixed(name: &'static str) -> Self {
        Service { name: Cow::Borrowed(name), _types: PhantomData }
    }

    /// `<parent>/<leaf>`, for example a node's `params`.
    pub fn under(parent: &str, leaf: &str) -> Result<Self, NameError> {
        validate(parent)?;
        validate(leaf)?;
        Ok(Service { name: Cow::Owned(join(parent, leaf)), _types: PhantomData })
    }

    /// The name, relative to the namespace.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The full key of this service in `ns`.
    pub fn key(&self, ns: &Namespace) -> String {
        join(ns.as_str(), &self.name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_with_wildcards_or_empty_chunks_are_rejected() {
        for bad in ["", "a//b", "/a", "a/", "a/*", "a/**", "x$y", "@admin", "a/_braco/b", "a b"] {
            assert!(validate(bad).is_err(), "{bad:?} was accepted");
        }
        for good in ["joint_states", "joint1_position_controller/command", "00_to_01"] {
            assert!(validate(good).is_ok(), "{good:?} was rejected");
        }
    }

    #[test]
    fn a_namespace_drops_ros_slashes_and_refuses_wildcards() {
        assert_eq!(Namespace::new("/arm_model/").unwrap().as_str(), "arm_model");
        assert!(Namespace::new("lab/*/arm").is_err());
        let ns = Namespace::new("arm_model").unwrap();
        assert_eq!(ns.prefixed("lab/alice").unwrap().as_str(), "lab/alice/arm_model");
        assert_eq!(ns.prefixed("").unwrap(), ns);
        assert_eq!(ns.root(), ns);
        assert_eq!(ns.everything(), "arm_model/**");
        assert!(ns.join_name("a/**").is_err());
    }
}
