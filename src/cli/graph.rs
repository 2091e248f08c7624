//! `braco node list`.

use std::time::Duration;

use braco_runtime::graph::{self, Entity};

use super::ConnectArgs;

#[derive(clap::Subcommand)]
pub(super) enum NodeCommand {
    /// List the nodes on the network (found through Zenoh liveliness, no master).
    ///
    /// Example: `braco node list --namespace arm_model`
    List(ListArgs),
}

#[derive(clap::Args)]
pub(super) struct ListArgs {
    /// Only under this namespace (e.g. `lab/alice`).
    #[arg(long, short = 'n')]
    pub namespace: Option<String>,
    /// Print JSON, one object per line.
    #[arg(long)]
    pub json: bool,
    /// How long to wait for answers, s.
    #[arg(long, default_value_t = 1.0)]
    pub wait: f64,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

pub(super) async fn snapshot(args: &ListArgs) -> anyhow::Result<Vec<graph::GraphEntry>> {
    let session = args.connect.open().await?;
    // Give scouting a moment to find peers before asking.
    tokio::time::sleep(Duration::from_millis(if args.connect.connect.is_empty() { 300 } else { 100 })).await;
    let entries = graph::snapshot(&session, args.namespace.as_deref(), Duration::from_secs_f64(args.wait)).await?;
    braco_runtime::close(&session).await;
    Ok(entries)
}

pub(super) async fn run_node(command: NodeCommand) -> anyhow::Result<()> {
    let NodeCommand::List(args) = command;
    let entries = snapshot(&args).await?;
    let nodes: Vec<_> = entries.iter().filter(|e| e.entity == Entity::Node).collect();
    if nodes.is_empty() && !args.json {
        eprintln!("no nodes found (is `braco launch` running? across machines, check --connect)");
    }
    for n in nodes {
        if args.json {
            println!("{}", serde_json::json!({"namespace": n.namespace, "node": n.node}));
        } else {
            println!("/{}/{}", n.namespace, n.node);
        }
    }
    Ok(())
}
