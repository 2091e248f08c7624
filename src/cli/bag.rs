//! `braco record` and `braco replay`: what `rosbag record` and `rosbag play` did.
//!
//! The file is MCAP (<https://mcap.dev>), the format of ROS 2 bags, written with Foxglove's
//! `mcap` crate, uncompressed. One channel per key and encoding: the channel's topic is the
//! full Zenoh key (`arm_model/joint_states`), its message encoding the Zenoh encoding
//! (`application/postcard;JointState`), and each message holds the payload's bytes as they
//! were on the wire, with the wall-clock time it arrived as its log time. A replay puts the
//! same bytes back on the same keys (or under another namespace) with the same spacing.
//!
//! Why not the .rrd file of the logger: it holds what the viewer draws (transforms, scalars),
//! not the messages, so nothing could be put back on Zenoh from it.

use std::{
    collections::{BTreeMap, HashMap},
    io::BufWriter,
    path::PathBuf,
    time::{Duration, Instant, SystemTime, UNIX_EPOCH},
};

use anyhow::Context;
use zenoh::handlers::FifoChannel;

use super::ConnectArgs;

#[derive(clap::Args)]
pub struct RecordArgs {
    /// The namespace to record (`arm_model`, `lab/alice/arm_model`); every key under it.
    pub namespace: String,
    /// The MCAP file to write.
    #[arg(long, short = 'o', value_name = "FILE.mcap")]
    pub output: PathBuf,
    /// Stop after this many seconds (default: at Ctrl-C).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Leave out the 1 kHz hardware topics (`hardware/state`, `hardware/effort`, `hardware/position`, `clock`).
    #[arg(long)]
    pub no_hardware: bool,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

#[derive(clap::Args)]
pub struct ReplayArgs {
    /// An MCAP file written by `braco record`.
    pub file: PathBuf,
    /// Replay speed: 2 plays twice as fast.
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Put the messages under this namespace instead of the recorded one.
    #[arg(long)]
    pub namespace: Option<String>,
    /// Only keys that match this Zenoh key expression (`arm_model/joint_states`, `**/tf`).
    #[arg(long)]
    pub only: Option<String>,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

/// The namespace a recording was made of, kept in the file's metadata.
const NAMESPACE_METADATA: &str = "braco";

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

pub async fn record(args: RecordArgs) -> anyhow::Result<()> {
    let ns = args.namespace.trim_matches('/').to_string();
    braco_msgs::validate_name(&ns).with_context(|| format!("namespace `{ns}`"))?;
    if let Some(d) = args.duration {
        anyhow::ensure!(d > 0.0 && d.is_finite(), "--duration must be a positive number of seconds");
    }
    let file = std::fs::File::create(&args.output).with_context(|| format!("cannot create {}", args.output.display()))?;
    let mut writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("braco")
        .library(concat!("braco ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(file))?;
    writer.write_metadata(&mcap::records::Metadata {
        name: NAMESPACE_METADATA.into(),
        metadata: BTreeMap::from([("namespace".to_string(), ns.clone())]),
    })?;
    let session = args.connect.open().await?;
    let key = format!("{ns}/**");
    let sub =
        session.declare_subscriber(&key).with(FifoChannel::new(65536)).await.map_err(|e| anyhow::anyhow!("subscribing to {key}: {e}"))?;
    eprintln!("recording {key} to {} (Ctrl-C stops)", args.output.display());
    let mut channels: HashMap<(String, String), u16> = HashMap::new();
    let mut count: u64 = 0;
    let mut sequence: HashMap<u16, u32> = HashMap::new();
    let start = Instant::now();
    let deadline = args.duration.map(|d| start + Duration::from_secs_f64(d));
    let stop = braco_runtime::shutdown_signal();
    tokio::pin!(stop);
    let mut progress = tokio::time::interval(Duration::from_secs(5));
    progress.tick().await;
    loop {
        let until = async {
            match deadline {
                Some(d) => tokio::time::sleep_until(d.into()).await,
                None => std::future::pending().await,
            }
        };
        let sample = tokio::select! {
            s = sub.recv_async() => match s { Ok(s) => s, Err(_) => break },
            _ = &mut stop => break,
            _ = until => break,
            _ = progress.tick() => {
                eprintln!("  {count} messages on {} keys, {:.0} s", channels.len(), start.elapsed().as_secs_f64());
                continue;
            }
        };
        let topic = sample.key_expr().as_str().to_string();
        if args.no_hardware {
            let rel = topic.strip_prefix(&format!("{ns}/")).unwrap_or(&topic);
            if matches!(rel, "hardware/state" | "hardware/effort" | "hardware/position" | "clock") {
                continue;
            }
        }
        let encoding = sample.encoding().to_string();
        let id = match channels.get(&(topic.clone(), encoding.clone())) {
            Some(id) => *id,
            None => {
                let mut meta = BTreeMap::new();
                if let Some(t) = braco_msgs::registry::schema_of(&encoding) {
                    meta.insert("braco_type".to_string(), t.to_string());
                }
                let id = writer.add_channel(0, &topic, &encoding, &meta)?;
                channels.insert((topic, encoding), id);
                id
            }
        };
        let seq = sequence.entry(id).or_insert(0);
        *seq += 1;
        let t = now_ns();
        let header = mcap::records::MessageHeader { channel_id: id, sequence: *seq, log_time: t, publish_time: t };
        writer.write_to_known_channel(&header, &sample.payload().to_bytes())?;
        count += 1;
    }
    writer.finish()?;
    eprintln!(
        "recorded {count} messages on {} keys in {:.1} s to {}",
        channels.len(),
        start.elapsed().as_secs_f64(),
        args.output.display()
    );
    let _ = session.close().await;
    Ok(())
}

pub async fn replay(args: ReplayArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.rate > 0.0 && args.rate.is_finite(), "--rate must be positive");
    let bytes = std::fs::read(&args.file).with_context(|| format!("cannot read {}", args.file.display()))?;
    anyhow::ensure!(
        bytes.starts_with(mcap::MAGIC),
        "{} is not an MCAP file (it does not start with MCAP's magic bytes); `braco record` writes them",
        args.file.display()
    );
    let recorded_ns = recorded_namespace(&bytes);
    let only = match &args.only {
        Some(k) => Some(zenoh::key_expr::KeyExpr::try_from(k.as_str()).map_err(|e| anyhow::anyhow!("--only `{k}`: {e}"))?),
        None => None,
    };
    let session = args.connect.open().await?;
    // Publishers declared once per key: what a recorded node did.
    let mut publishers: HashMap<(String, String), zenoh::pubsub::Publisher<'static>> = HashMap::new();
    let mut first: Option<u64> = None;
    let start = Instant::now();
    let mut count = 0u64;
    let stop = braco_runtime::shutdown_signal();
    tokio::pin!(stop);
    let stream = mcap::MessageStream::new(&bytes).with_context(|| format!("{} is not an MCAP file", args.file.display()))?;
    for message in stream {
        let message = message.with_context(|| format!("{}: a damaged record after {count} messages", args.file.display()))?;
        let key = match (&args.namespace, &recorded_ns) {
            (Some(to), Some(from)) => match message.channel.topic.strip_prefix(from.as_str()) {
                Some(rest) => format!("{}{rest}", to.trim_matches('/')),
                None => message.channel.topic.clone(),
            },
            _ => message.channel.topic.clone(),
        };
        if let Some(only) = &only {
            match zenoh::key_expr::KeyExpr::try_from(key.as_str()) {
                Ok(k) if only.intersects(&k) => {}
                _ => continue,
            }
        }
        let t0 = *first.get_or_insert(message.log_time);
        let due = start + Duration::from_nanos(((message.log_time.saturating_sub(t0)) as f64 / args.rate) as u64);
        tokio::select! {
            _ = tokio::time::sleep_until(due.into()) => {}
            _ = &mut stop => break,
        }
        let encoding = message.channel.message_encoding.clone();
        let publisher = match publishers.get(&(key.clone(), encoding.clone())) {
            Some(p) => p,
            None => {
                let p = session
                    .declare_publisher(key.clone())
                    .encoding(zenoh::bytes::Encoding::from(encoding.clone()))
                    .await
                    .map_err(|e| anyhow::anyhow!("publishing on `{key}`: {e}"))?;
                publishers.entry((key.clone(), encoding)).or_insert(p)
            }
        };
        publisher.put(message.data.into_owned()).await.map_err(|e| anyhow::anyhow!("publishing on `{key}`: {e}"))?;
        count += 1;
    }
    eprintln!("replayed {count} messages from {} in {:.1} s", args.file.display(), start.elapsed().as_secs_f64());
    drop(publishers);
    let _ = session.close().await;
    Ok(())
}

/// The namespace `braco record` wrote in the file's metadata.
fn recorded_namespace(bytes: &[u8]) -> Option<String> {
    let summary = mcap::Summary::read(bytes).ok().flatten()?;
    for index in &summary.metadata_indexes {
        if index.name == NAMESPACE_METADATA {
            if let Ok(m) = mcap::read::metadata(bytes, index) {
                return m.metadata.get("namespace").cloned();
            }
        }
    }
    None
}
