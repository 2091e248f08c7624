//! Typed topic and service names, relative to a namespace.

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
        Ok(Topic { name: Cow::Owned(format!("{parent}/{leaf}")), _type: PhantomData })
    }

    /// The name, relative to the namespace.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The message type's name.
    pub fn type_name(&self) -> &'static str {
        T::TYPE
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

impl<Req: Message, Resp: Message> Service<Req, Resp> {
    /// A service with a fixed name, known valid at compile time.
    pub const fn fixed(name: &'static str) -> Self {
        Service { name: Cow::Borrowed(name), _types: PhantomData }
    }

    /// `<parent>/<leaf>`, for example a node's `params`.
    pub fn under(parent: &str, leaf: &str) -> Result<Self, NameError> {
        validate(parent)?;
        validate(leaf)?;
        Ok(Service { name: Cow::Owned(format!("{parent}/{leaf}")), _types: PhantomData })
    }

    /// The name, relative to the namespace.
    pub fn name(&self) -> &str {
        &self.name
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
}
