//! `braco topic list|echo|pub|hz`.

use std::{
    collections::BTreeMap,
    time::{Duration, Instant},
};

use braco_msgs::{registry, Format};
use braco_runtime::graph::Entity;

use super::{graph, ros_key, ConnectArgs};

#[derive(clap::Subcommand)]
pub(super) enum TopicCommand {
    /// List the topics that nodes publish or subscribe to, with their types.
    ///
    /// Example: `braco topic list`
    List(graph::ListArgs),
    /// Print each message on a key, decoded to JSON whatever its encoding.
    ///
    /// Example: `braco topic echo arm_model/joint_states --count 1`
    Echo(EchoArgs),
    /// Publish a message given as JSON.
    ///
    /// Example: `braco topic pub arm_model/joint1_position_controller/command 0.5`
    Pub(PubArgs),
    /// Measure how often messages arrive on a key.
    ///
    /// Example: `braco topic hz arm_model/joint_states --duration 3`
    Hz(HzArgs),
}

#[derive(clap::Args)]
pub(super) struct EchoArgs {
    /// The key (a leading `/` is dropped; wildcards `*` and `**` work).
    pub key: String,
    /// Stop after this many messages.
    #[arg(long, short = 'n')]
    pub count: Option<usize>,
    /// One compact JSON object per line, with the key: `{"key": …, "type": …, "msg": …}`.
    #[arg(long)]
    pub json: bool,
    /// Give up after this many seconds without the count reached (exit code 1).
    #[arg(long)]
    pub timeout: Option<f64>,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

#[derive(clap::Args)]
pub(super) struct PubArgs {
    /// The key (a leading `/` is dropped).
    pub key: String,
    /// The message as JSON, e.g. `0.5` or `{"position": [0.1, 0.2, 0.3]}`.
    #[arg(allow_hyphen_values = true)]
    pub json: String,
    /// The message type (e.g. `Float64`); sent as postcard. Without it the JSON is sent as is.
    #[arg(long = "type", short = 't')]
    pub type_name: Option<String>,
    /// With --type: send JSON instead of postcard.
    #[arg(long, default_value = "postcard")]
    pub format: Format,
    /// Publish repeatedly at this rate, Hz.
    #[arg(long, short = 'r')]
    pub rate: Option<f64>,
    /// s to wait for a subscriber before the first message (then it is published anyway).
    #[arg(long, default_value_t = 5.0)]
    pub wait: f64,
    /// Number of messages (default 1, or forever with --rate).
    #[arg(long, short = 'n')]
    pub count: Option<usize>,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

#[derive(clap::Args)]
pub(super) struct HzArgs {
    /// The key.
    pub key: String,
    /// Stop after this many seconds (default: until Ctrl-C).
    #[arg(long)]
    pub duration: Option<f64>,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

pub(super) async fn run(command: TopicCommand) -> anyhow::Result<()> {
    match command {
        TopicCommand::List(args) => list(args).await,
        TopicCommand::Echo(args) => echo(args).await,
        TopicCommand::Pub(args) => publish(args).await,
        TopicCommand::Hz(args) => hz(args).await,
    }
}

async fn list(args: graph::ListArgs) -> anyhow::Result<()> {
    let entries = graph::snapshot(&args).await?;
    // key -> (type, publishers, subscribers)
    let mut topics: BTreeMap<String, (String, Vec<String>, Vec<String>)> = BTreeMap::new();
    for e in &entries {
        let (type_name, is_pub) = match &e.entity {
            Entity::Publisher { type_name, .. } => (type_name, true),
            Entity::Subscriber { type_name, .. } => (type_name, false),
            _ => continue,
        };
        let Some(key) = e.full_key() else { continue };
        let entry = topics.entry(key).or_insert_with(|| (type_name.clone(), vec![], vec![]));
        let who = format!("{}/{}", e.namespace, e.node);
        if is_pub {
            entry.1.push(who)
        } else {
            entry.2.push(who)
        }
    }
    if topics.is_empty() && !args.json {
        eprintln!("no topics found (is `braco launch` running?)");
    }
    for (key, (type_name, pubs, subs)) in topics {
        if args.json {
            println!("{}", serde_json::json!({"key": key, "type": type_name, "publishers": pubs, "subscribers": subs}));
        } else {
            println!("/{key} [{type_name}] {} publisher(s), {} subscriber(s)", pubs.len(), subs.len());
        }
    }
    Ok(())
}

async fn echo(args: EchoArgs) -> anyhow::Result<()> {
    let session = args.connect.open().await?;
    let key = ros_key(&args.key);
    let sub = session.declare_subscriber(key.clone()).await.map_err(|e| anyhow::anyhow!("cannot subscribe to `{key}`: {e}"))?;
    let deadline = args.timeout.map(|t| Instant::now() + Duration::from_secs_f64(t));
    let mut seen = 0;
    while args.count.is_none_or(|n| seen < n) {
        let next = sub.recv_async();
        let sample = match deadline {
            Some(d) => match tokio::time::timeout_at(d.into(), next).await {
                Ok(s) => s,
                Err(_) => anyhow::bail!("timed out after {seen} message(s) on `{key}`"),
            },
            None => tokio::select! {
                s = next => s,
                _ = braco_runtime::shutdown_signal() => break,
            },
        };
        let Ok(sample) = sample else { break };
        let encoding = sample.encoding().to_string();
        let type_name = registry::schema_of(&encoding).unwrap_or("").to_string();
        let msg = match registry::any_to_json(&sample.payload().to_bytes(), &encoding) {
            Ok(v) => v,
            Err(e) => {
                eprintln!("warning: {}: {e}", sample.key_expr());
                continue;
            }
        };
        if args.json {
            println!("{}", serde_json::json!({"key": sample.key_expr().as_str(), "type": type_name, "msg": msg}));
        } else {
            println!("# /{} [{}]", sample.key_expr(), if type_name.is_empty() { "json" } else { &type_name });
            println!("{}", serde_json::to_string_pretty(&msg)?);
            println!("---");
        }
        seen += 1;
    }
    braco_runtime::close(&session).await;
    Ok(())
}

async fn publish(args: PubArgs) -> anyhow::Result<()> {
    let key = ros_key(&args.key);
    braco_runtime::graph::validate_full_key(&key)?;
    let value: serde_json::Value =
        serde_json::from_str(&args.json).map_err(|e| anyhow::anyhow!("the message is not JSON ({e}): {}", args.json))?;
    let (payload, encoding) = match &args.type_name {
        Some(t) => (registry::encode_json(t, value, args.format)?, args.format.encoding(t)),
        None => (serde_json::to_vec(&value)?, braco_msgs::JSON_ENCODING.to_string()),
    };
    if args.rate.is_some_and(|r| !(r > 0.0 && r.is_finite())) {
        anyhow::bail!("--rate must be a positive number of Hz");
    }
    let session = args.connect.open().await?;
    let publisher = session
        .declare_publisher(key.clone())
        .encoding(encoding.as_str())
        .await
        .map_err(|e| anyhow::anyhow!("cannot publish on `{key}`: {e}"))?;
    // Zenoh drops what is published before it knows of a subscriber: wait for one (Zenoh's
    // matching status), then publish anyway.
    if !braco_runtime::wait_for_subscriber(&publisher, Duration::from_secs_f64(args.wait)).await {
        eprintln!("nothing subscribes to /{key} (yet?); publishing anyway");
    }
    let count = args.count.unwrap_or(if args.rate.is_some() { usize::MAX } else { 1 });
    let mut ticker = tokio::time::interval(Duration::from_secs_f64(1.0 / args.rate.unwrap_or(10.0)));
    for i in 0..count {
        tokio::select! {
            _ = ticker.tick() => {}
            _ = braco_runtime::shutdown_signal() => break,
        }
        publisher.put(payload.clone()).await.map_err(|e| anyhow::anyhow!("put on `{key}`: {e}"))?;
        if i == 0 || args.rate.is_none() {
            eprintln!("published on /{key} ({encoding})");
        }
    }
    // Let the last message leave before closing.
    tokio::time::sleep(Duration::from_millis(100)).await;
    braco_runtime::close(&session).await;
    Ok(())
}

async fn hz(args: HzArgs) -> anyhow::Result<()> {
    let session = args.connect.open().await?;
    let key = ros_key(&args.key);
    let sub = session.declare_subscriber(key.clone()).await.map_err(|e| anyhow::anyhow!("cannot subscribe to `{key}`: {e}"))?;
    let start = Instant::now();
    let end = args.duration.map(|d| start + Duration::from_secs_f64(d));
    let mut stamps: Vec<Instant> = Vec::new();
    let mut report = tokio::time::interval(Duration::from_secs(1));
    report.tick().await;
    loop {
        tokio::select! {
            s = sub.recv_async() => { if s.is_err() { break } stamps.push(Instant::now()); }
            _ = report.tick() => print_rate(&key, &stamps),
            _ = braco_runtime::shutdown_signal() => break,
            _ = sleep_until(end) => break,
        }
    }
    print_rate(&key, &stamps);
    braco_runtime::close(&session).await;
    Ok(())
}

async fn sleep_until(end: Option<Instant>) {
    match end {
        Some(t) => tokio::time::sleep_until(t.into()).await,
        None => std::future::pending().await,
    }
}

fn print_rate(key: &str, stamps: &[Instant]) {
    if stamps.len() < 2 {
        println!("/{key}: no messages yet");
        return;
    }
    let gaps: Vec<f64> = stamps.windows(2).map(|w| (w[1] - w[0]).as_secs_f64()).collect();
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let var = gaps.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / gaps.len() as f64;
    println!(
        "/{key}: average rate {:.2} Hz over {} messages; min {:.4} s, max {:.4} s, std dev {:.5} s",
        1.0 / mean,
        stamps.len(),
        gaps.iter().cloned().fold(f64::INFINITY, f64::min),
        gaps.iter().cloned().fold(0.0, f64::max),
        var.sqrt()
    );
}
