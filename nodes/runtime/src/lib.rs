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
//! ```no_run
//! # async fn demo() -> Result<(), braco_runtime::Error> {
//! use braco_msgs::{topics, Float64};
//! use braco_runtime::{Namespace, Node, NodeOptions, Queue, SessionConfig};
//!
//! let session = SessionConfig::default().open().await?;
//! let ns = Namespace::new("arm_model")?;
//! let node = Node::new(&session, &ns, "talker", NodeOptions::default()).await?;
//! let command = topics::controller_command("joint1_position_controller").unwrap();
//! let publisher = node.publisher(&command).await?;
//! publisher.put(&Float64 { data: 0.5 }).await?;
//! let mut sub = node.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await?;
//! let state = sub.recv().await?;
//! # Ok(()) }
//! ```

mod config;
mod error;
pub mod graph;
mod node;
mod params;
mod pubsub;
mod service;

pub use config::{Mode, SessionConfig};
pub use error::Error;
pub use node::{Namespace, Node, NodeOptions};
pub use params::{in_range, Param, ParamInfo, ParamRequest};
pub use pubsub::{wait_for_subscriber, Publisher, Queue, Received, Subscriber};
pub use service::{Client, ServiceHandle};
pub use zenoh::Session;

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
                    let _ = tokio::signal::ctrl_c().await;
                }
            }
        }
    }
    #[cfg(not(unix))]
    {
        async {
            let _ = tokio::signal::ctrl_c().await;
        }
    }
}
