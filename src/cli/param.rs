//! `braco param list|get|set`.

use serde_json::json;

use super::{ros_key, service::call_json, ConnectArgs};

#[derive(clap::Subcommand)]
pub(super) enum ParamCommand {
    /// List a node's parameters with their values.
    ///
    /// Example: `braco param list arm_model/controller_manager`
    List(NodeArg),
    /// Print one parameter.
    ///
    /// Example: `braco param get arm_model/controller_manager joint1_position_controller/pid/p`
    Get(GetArgs),
    /// Set a parameter (JSON value); the node validates it and applies it at once.
    ///
    /// Example: `braco param set arm_model/controller_manager joint1_position_controller/pid/p 150`
    Set(SetArgs),
}

#[derive(clap::Args)]
pub(super) struct NodeArg {
    /// The node, as `<namespace>/<node>` (see `braco node list`).
    pub node: String,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

#[derive(clap::Args)]
pub(super) struct GetArgs {
    /// The node, as `<namespace>/<node>`.
    pub node: String,
    /// The parameter.
    pub name: String,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

#[derive(clap::Args)]
pub(super) struct SetArgs {
    /// The node, as `<namespace>/<node>`.
    pub node: String,
    /// The parameter.
    pub name: String,
    /// The new value, as JSON (`150`, `true`, `"text"`).
    #[arg(allow_hyphen_values = true)]
    pub value: String,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

pub(super) async fn run(command: ParamCommand) -> anyhow::Result<()> {
    let (connect, node, request) = match command {
        ParamCommand::List(a) => (a.connect, a.node, json!("list")),
        ParamCommand::Get(a) => (a.connect, a.node, json!({ "get": a.name })),
        ParamCommand::Set(a) => {
            let value: serde_json::Value =
                serde_json::from_str(&a.value).or_else(|_| Ok::<_, anyhow::Error>(serde_json::Value::String(a.value.clone())))?;
            (a.connect, a.node, json!({ "set": { "name": a.name, "value": value } }))
        }
    };
    let key = params_key(&node)?;
    let answer = call_json(&connect, &key, &request, 5.0).await?;
    println!("{}", serde_json::to_string_pretty(&answer)?);
    Ok(())
}

/// The parameter service of a node given as `NAMESPACE/NODE` (`arm_model/controller_manager`,
/// a ROS name with its leading `/` or not).
fn params_key(node: &str) -> anyhow::Result<String> {
    let node = ros_key(node);
    let node = node.trim_end_matches('/');
    let (ns, name) = node.rsplit_once('/').ok_or_else(|| {
        anyhow::anyhow!("`{node}` is not NAMESPACE/NODE (like arm_model/controller_manager): `braco node list` lists them")
    })?;
    Ok(braco_msgs::services::params(name)?.key(&braco_msgs::Namespace::new(ns)?))
}
