//! `braco service call`.

use std::time::Duration;

use super::{ros_key, ConnectArgs};

#[derive(clap::Subcommand)]
pub(super) enum ServiceCommand {
    /// Call a service with a JSON request; print the answer as JSON.
    ///
    /// Example: `braco service call arm_model/fk/compute '{"position": [0, 0.5, -0.5]}'`
    Call(CallArgs),
}

#[derive(clap::Args)]
pub(super) struct CallArgs {
    /// The service key (a leading `/` is dropped).
    pub key: String,
    /// The request as JSON (default `{}`).
    #[arg(default_value = "{}", allow_hyphen_values = true)]
    pub request: String,
    /// How long to wait for the answer, s.
    #[arg(long, default_value_t = 5.0)]
    pub timeout: f64,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

pub(super) async fn run(command: ServiceCommand) -> anyhow::Result<()> {
    let ServiceCommand::Call(args) = command;
    let value: serde_json::Value =
        serde_json::from_str(&args.request).map_err(|e| anyhow::anyhow!("the request is not JSON ({e}): {}", args.request))?;
    let answer = call_json(&args.connect, &ros_key(&args.key), &value, args.timeout).await?;
    println!("{}", serde_json::to_string_pretty(&answer)?);
    Ok(())
}

/// Sends a JSON request to `key` and returns the first answer as JSON.
pub(super) async fn call_json(
    connect: &ConnectArgs,
    key: &str,
    request: &serde_json::Value,
    timeout: f64,
) -> anyhow::Result<serde_json::Value> {
    braco_runtime::graph::validate_full_key(key)?;
    let session = connect.open().await?;
    if connect.connect.is_empty() {
        // Peers found by multicast need a moment before a query reaches them.
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    let replies = session
        .get(key)
        .payload(serde_json::to_vec(request)?)
        .encoding(braco_msgs::JSON_ENCODING)
        .timeout(Duration::from_secs_f64(timeout))
        .await
        .map_err(|e| anyhow::anyhow!("query `{key}`: {e}"))?;
    let reply = replies
        .recv_async()
        .await
        .map_err(|_| anyhow::anyhow!("no answer from `{key}` within {timeout} s: is its node running (`braco node list`)?"))?;
    let out = match reply.result() {
        Ok(sample) => braco_msgs::registry::any_to_json(&sample.payload().to_bytes(), &sample.encoding().to_string())
            .map_err(|e| anyhow::anyhow!("answer from `{key}`: {e}")),
        Err(err) => Err(anyhow::anyhow!("`{key}` refused: {}", String::from_utf8_lossy(&err.payload().to_bytes()))),
    };
    braco_runtime::close(&session).await;
    out
}
