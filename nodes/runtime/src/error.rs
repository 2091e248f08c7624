use braco_msgs::{DecodeError, NameError};

/// What can go wrong in the runtime. Each variant names the key (or endpoint) concerned.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The Zenoh session could not be opened.
    #[error("could not open a Zenoh session: {reason}\n  hint: {hint}")]
    Open {
        /// Zenoh's own message.
        reason: String,
        /// What to check.
        hint: String,
    },
    /// The Zenoh configuration is invalid.
    #[error("invalid Zenoh configuration: {0}")]
    Config(String),
    /// An environment variable braco reads has a value it cannot use.
    #[error("environment variable {var}: {reason}")]
    Env {
        /// The variable.
        var: &'static str,
        /// What is wrong with its value, and what it may be.
        reason: String,
    },
    /// A node cannot start with what it was given: its robot, parameters or files.
    #[error("node `{node}` cannot start: {reason}")]
    Setup {
        /// The node's name.
        node: String,
        /// What is wrong, and where (file, line, element).
        reason: String,
    },
    /// A namespace, node or topic name is not a valid key.
    #[error(transparent)]
    Name(#[from] NameError),
    /// A payload did not decode as the expected message.
    #[error("on `{key}`: {source}")]
    Decode {
        /// The key it arrived on.
        key: String,
        /// Why it did not decode.
        source: DecodeError,
    },
    /// A service answered with an error.
    #[error("service `{key}` answered with an error: {message}")]
    Service {
        /// The service's key.
        key: String,
        /// The error it sent.
        message: String,
    },
    /// Nobody answered in time.
    #[error("no answer from `{key}` within {seconds} s: is the node running (`braco node list`)?")]
    Timeout {
        /// The key queried.
        key: String,
        /// The timeout, s.
        seconds: f64,
    },
    /// A parameter could not be set.
    #[error("parameter `{name}`: {reason}")]
    Param {
        /// The parameter.
        name: String,
        /// Why.
        reason: String,
    },
    /// The subscription or session was closed.
    #[error("`{0}` was closed")]
    Closed(String),
    /// Any other Zenoh error, with the key concerned.
    #[error("zenoh error on `{key}`: {source}")]
    Zenoh {
        /// The key concerned.
        key: String,
        /// Zenoh's error.
        source: zenoh::Error,
    },
}

impl Error {
    /// A Zenoh operation on `key` failed.
    pub fn zenoh(key: impl Into<String>, source: zenoh::Error) -> Self {
        Error::Zenoh { key: key.into(), source }
    }
}
