//! The small runtime every braco node shares: a [`Node`] with a name and a namespace,
//! typed [`Publisher`]s and [`Subscriber`]s, services ([`Node::serve`], [`Client`]),
//! parameters served by a queryable per node ([`Param`]), and discovery through Zenoh
//! liveliness tokens ([`graph`]).
//!
//! It does not own any algorithm: a node is a thin wrapper that feeds messages to plain
//! Rust code (a PID, a solver, a physics step) and publishes what comes out.
//!
//! Bad input never stops a node: a payload that does not decode is logged, published on
//! the namespace's `rosout` topic as a [`braco_msgs::Log`], and dropped.
//!
//! ```
//! # #[tokio::main(flavor = "multi_thread", worker_threads = 2)]
//! # async fn main() -> Result<(), braco_runtime::Error> {
//! use braco_msgs::{topics, Float64};
//! use braco_runtime::{Namespace, Node, NodeOptions, Queue, SessionConfig};
//!
//! // On this machine only (no multicast, nobody else to meet): a teaching example.
//! let session = SessionConfig::loopback(&[]).open().await?;
//! let ns = Namespace::new("arm_model")?;
//! let node = Node::new(&session, &ns, "talker", NodeOptions::default()).await?;
//! let command = topics::controller_command("joint1_position_controller")?;
//! let mut commands = node.subscriber(&command, Queue::Fifo(8)).await?;
//! let publisher = node.publisher(&command).await?;
//! publisher.put(&Float64 { data: 0.5 }).await?;
//! assert_eq!(commands.recv().await?.data, 0.5);
//! assert_eq!(publisher.key(), "arm_model/joint1_position_controller/command");
//! # Ok(()) }
//! ```

mod config;
mod error;
pub mod graph;
mod node;
mod params;
mod pubsub;
mod service;

pub use braco_msgs::Namespace;
pub use config::{Mode, SessionConfig};
pub use error::Error;
pub use node::{Node, NodeOptions};
pub use params::{in_range, Param, ParamInfo, ParamRequest, Refused};
pub use pubsub::{wait_for_subscriber, Listener, Publisher, Queue, Received, Subscriber};
pub use service::{Client, ServiceHandle};
pub use zenoh::Session;

/// Closes a session at the end of a command: what it still had to send is flushed. A failure
/// is only logged, since the process is ending anyway.
pub async fn close(session: &Session) {
    if let Err(e) = session.close().await {
        tracing::debug!("closing the Zenoh session: {e}");
    }
}

/// Resolves when the process gets Ctrl-C (SIGINT) or SIGTERM: await it, then drop the
/// nodes so that their liveliness tokens are withdrawn.
///
/// The handlers are installed when this is called, not when it is first awaited: call it
/// before a process says it is ready, so that a signal sent at once is not lost (which would
/// kill the process with the signal's default action).
pub fn shutdown_signal() -> impl std::future::Future<Output = ()> + Send {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{signal, SignalKind};
        let int = signal(SignalKind::interrupt());
        let term = signal(SignalKind::terminate());
        async move {
            match (int, term) {
                (Ok(mut int), Ok(mut term)) => {
                    tokio::select! {
                        _ = int.recv() => {}
                        _ = term.recv() => {}
                    }
                }
                _ => {
                    if let Err(e) = tokio::signal::ctrl_c().await {
                        tracing::warn!("no signal handler could be installed ({e}): stop this process with SIGKILL");
                        std::future::pending::<()>().await;
                    }
                }
            }
        }
    }
    #[cfg(not(unix))]
    {
        async {
            if let Err(e) = tokio::signal::ctrl_c().await {
                tracing::warn!("no Ctrl-C handler could be installed ({e})");
                std::future::pending::<()>().await;
            }
        }
    }
}
