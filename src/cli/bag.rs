//! `braco record` and `braco replay`: what `ros2 bag record` and `ros2 bag play` do.
//!
//! A recording is a rosbag2 MCAP file by default (ROS 2 types, CDR, ROS-style topic names,
//! `metadata.yaml` when the output is a folder), as ROS 2 tools read it (the tests use
//! `rosbags` and Foxglove's `mcap-ros2-support`); `--format braco` keeps every Zenoh payload byte for byte instead. A replay
//! reads either, and rosbag2's sqlite3 bags too, and puts braco's messages on the matching keys
//! with the recorded spacing. The files are `braco_bag`'s, the conversions `braco_ros2`'s.
//!
//! Why not the .rrd file of the logger: it holds what the viewer draws (transforms, scalars),
//! not the messages, so nothing could be put back on Zenoh from it.

use std::{
    collections::{BTreeMap, HashMap},
    ops::ControlFlow,
    path::PathBuf,
    time::{Duration, Instant, SystemTime, UNIX_EPOCH},
};

use anyhow::Context;
use braco_msgs::{Format as Wire, JointGoal, Message};
use braco_ros2::Decoded;
use zenoh::handlers::FifoChannel;

use super::ConnectArgs;

#[derive(clap::Args)]
pub(super) struct RecordArgs {
    /// The namespace to record (`arm_model`, `lab/alice/arm_model`); every key under it.
    #[arg(required_unless_present = "recover")]
    pub namespace: Option<String>,
    /// Where: a folder (a rosbag2 bag: FOLDER/FOLDER_0.mcap and metadata.yaml) or FILE.mcap.
    /// With --recover: where the mended bag goes (default: in place of BAG, kept as BAG.broken).
    #[arg(long, short = 'o', value_name = "DIR_OR_FILE.mcap", required_unless_present = "recover")]
    pub output: Option<PathBuf>,
    /// Mend a bag whose recorder was killed, lost power or ran out of disk before it closed
    /// the file: keeps every whole message, writes the summary (and metadata.yaml), and says
    /// what was lost. Records nothing.
    #[arg(long, value_name = "BAG", conflicts_with_all = ["namespace", "format", "duration", "no_hardware"])]
    pub recover: Option<PathBuf>,
    /// `ros2`: ROS 2 types in CDR, which ROS tools read; `braco`: the Zenoh payloads as they were.
    #[arg(long, default_value = "ros2", value_parser = ["ros2", "braco"])]
    pub format: String,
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
pub(super) struct ReplayArgs {
    /// A rosbag2 bag (its folder, an .mcap or a .db3 file) or a recording in braco's format.
    #[arg(value_name = "BAG")]
    pub file: PathBuf,
    /// Replay speed: 2 plays twice as fast.
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Put the messages under this namespace: in place of the one braco recorded, or in front
    /// of a ROS bag's topics (`/joint_states` → `NAMESPACE/joint_states`).
    #[arg(long)]
    pub namespace: Option<String>,
    /// A topic onto a key of your choice, under --namespace if given: `/their/joint_states=joint_states`.
    /// Joint states mapped onto `fk/goal` become FK goals, which drive the simulated arm.
    #[arg(long = "map", value_name = "TOPIC=KEY")]
    pub maps: Vec<String>,
    /// Only keys that match this Zenoh key expression (`arm_model/joint_states`, `**/tf`).
    #[arg(long)]
    pub only: Option<String>,
    /// Publish nothing: list the bag's topics, their types and counts, and the key each would
    /// be replayed on with these --namespace and --map (what `ros2 bag info` shows, and more).
    #[arg(long)]
    pub info: bool,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// How long a replay waits for a subscriber on its first key before it starts.
const FIRST_SUBSCRIBER_WAIT: Duration = Duration::from_secs(1);

/// How often the recorder closes its chunk and puts it on the disk: what a crash can lose.
const FLUSH_EVERY: Duration = Duration::from_nanos(braco_bag::CHUNK_SECONDS_NS);

pub(super) async fn record(args: RecordArgs) -> anyhow::Result<()> {
    if let Some(bag) = &args.recover {
        return recover(bag, args.output.as_deref());
    }
    let (Some(ns_arg), Some(output)) = (&args.namespace, &args.output) else {
        anyhow::bail!("give the NAMESPACE to record and -o DIR_OR_FILE.mcap, or --recover BAG");
    };
    let namespace = braco_msgs::Namespace::new(ns_arg).with_context(|| format!("namespace `{ns_arg}`"))?;
    let ns = namespace.to_string();
    if let Some(d) = args.duration {
        anyhow::ensure!(d > 0.0 && d.is_finite(), "--duration must be a positive number of seconds");
    }
    let format: braco_bag::Format = args.format.parse().map_err(anyhow::Error::msg)?;
    let mut writer = braco_bag::Writer::create(output, format, &ns)?;
    let session = args.connect.open().await?;
    let key = namespace.everything();
    let sub =
        session.declare_subscriber(&key).with(FifoChannel::new(65536)).await.map_err(|e| anyhow::anyhow!("subscribing to {key}: {e}"))?;
    eprintln!("recording {key} to {} ({} format; Ctrl-C stops)", writer.file().display(), args.format);
    let start = Instant::now();
    let deadline = args.duration.map(|d| start + Duration::from_secs_f64(d));
    let stop = braco_runtime::shutdown_signal();
    tokio::pin!(stop);
    let mut progress = tokio::time::interval(Duration::from_secs(5));
    progress.tick().await;
    let mut flush = tokio::time::interval(FLUSH_EVERY);
    flush.tick().await;
    let mut failed = None;
    let keep = |key: &str| {
        let rel = namespace.relative(key).unwrap_or(key);
        !(args.no_hardware && braco_msgs::topics::is_hardware(rel))
    };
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
                let s = writer.stats();
                eprintln!("  {} messages on {} topics, {:.1} MB, {:.0} s", s.messages, s.topics.len(), s.bytes as f64 / 1e6, start.elapsed().as_secs_f64());
                continue;
            }
            _ = flush.tick() => match writer.flush() {
                Ok(()) => continue,
                Err(e) => { failed = Some(e); break }
            },
        };
        if keep(sample.key_expr().as_str()) {
            if let Err(e) = write_sample(&mut writer, &sample) {
                failed = Some(e);
                break;
            }
        }
    }
    if let Some(e) = failed {
        return Err(stopped_writing(&session, &namespace, writer, output, e).await);
    }
    // What already arrived goes in too: a Ctrl-C loses nothing that was received.
    while let Ok(Some(sample)) = sub.try_recv() {
        if keep(sample.key_expr().as_str()) {
            if let Err(e) = write_sample(&mut writer, &sample) {
                return Err(stopped_writing(&session, &namespace, writer, output, e).await);
            }
        }
    }
    let file = writer.file().to_path_buf();
    let stats = writer.finish()?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "recorded {} messages on {} topics ({:.1} MB) in {seconds:.1} s to {}",
        stats.messages,
        stats.topics.len(),
        stats.bytes as f64 / 1e6,
        if output.is_dir() { output.display() } else { file.display() }
    );
    for (key, why) in &stats.untyped {
        eprintln!("  {key}: kept untyped ({}): {why}", braco_ros2::UNTYPED);
    }
    braco_runtime::close(&session).await;
    Ok(())
}

/// The recorder cannot write (a full disk, a file over its size limit, a disk gone): it says so
/// on stderr and on the namespace's `rosout`, closes the bag if it still can, and stops. The
/// rest of the launch is not touched. What it wrote up to its last flush is in the bag;
/// `braco record --recover` mends a bag that could not be closed.
async fn stopped_writing(
    session: &zenoh::Session,
    namespace: &braco_msgs::Namespace,
    writer: braco_bag::Writer,
    output: &std::path::Path,
    error: braco_bag::Error,
) -> anyhow::Error {
    let written = writer.stats().messages;
    let closed = writer.finish();
    let what = match &closed {
        Ok(_) => format!("the bag is closed and opens as it is ({written} messages before the failure)"),
        Err(_) => format!(
            "the bag could not be closed; `braco record --recover {} -o ELSEWHERE` mends it (on a disk with room)",
            output.display()
        ),
    };
    let msg = format!("recording stopped: cannot write {}: {error}; {what}", output.display());
    eprintln!("{msg}");
    let line = braco_msgs::Log {
        stamp: 0.0,
        level: braco_msgs::LogLevel::Error,
        node: "record".into(),
        key: output.display().to_string(),
        msg: msg.clone(),
    };
    let key = braco_msgs::topics::ROSOUT.key(namespace);
    if let Err(e) = session.put(key, line.encode(Wire::Postcard)).encoding(Wire::Postcard.encoding(braco_msgs::Log::TYPE)).await {
        eprintln!("  (could not say so on rosout: {e})");
    }
    braco_runtime::close(session).await;
    anyhow::anyhow!("{msg}")
}

/// `braco record --recover BAG [-o OUT]`.
fn recover(bag: &std::path::Path, output: Option<&std::path::Path>) -> anyhow::Result<()> {
    let r = braco_bag::recover(bag, output)?;
    let Some(mended) = &r.mended else {
        eprintln!("{} is whole (its summary and footer are there): nothing to mend; it opens as it is", bag.display());
        return Ok(());
    };
    let span = |ns: u64| time_of_day(ns);
    match &r.broken {
        Some(_) => eprintln!("mended {} in place: {} messages kept", bag.display(), r.kept.messages),
        None => eprintln!("mended {} into {}: {} messages kept", bag.display(), mended.display(), r.kept.messages),
    }
    if let Some(first) = r.kept.first_ns {
        eprintln!("  from {} to {} ({:.3} s)", span(first), span(r.kept.last_ns), (r.kept.last_ns - first) as f64 * 1e-9);
    }
    for (topic, t) in &r.kept.topics {
        eprintln!("  {topic}: {} ({})", t.count, t.type_name);
    }
    let lost = &r.lost;
    if r.kept.first_ns.is_some() {
        let after = match lost.last_write_ns {
            Some(w) if w > r.kept.last_ns => format!(
                "; the file was last written {:.3} s after it: about {} messages at this bag's mean rate",
                (w - r.kept.last_ns) as f64 * 1e-9,
                estimate(&r.kept, w)
            ),
            _ => String::new(),
        };
        eprintln!("lost: what arrived after {}, the last whole message kept{after}", span(r.kept.last_ns));
    } else {
        eprintln!("lost: every message (the file holds none whole)");
    }
    if lost.cut_message {
        eprintln!("  the message being written when the recorder stopped was cut short: 1 message lost");
    }
    if lost.bytes > 0 {
        eprintln!("  {} bytes at the end were no whole record (cut by the crash), dropped", lost.bytes);
    }
    if let Some(first) = r.kept.first_ns.filter(|_| r.kept.messages > 0) {
        // 31 bytes of record header a message (opcode, length, channel, sequence, two times).
        let record = r.kept.bytes as f64 / r.kept.messages as f64 + 31.0;
        let span = (r.kept.last_ns - first) as f64 * 1e-9;
        let per_second = if span > 0.0 { format!(", about {:.0}", r.kept.messages as f64 / span) } else { String::new() };
        eprintln!(
            "  a killed recorder loses no more than its {} KiB buffer held: at most about {:.0} messages of this bag's mean size; \
             a power cut, up to its last second{per_second}",
            braco_bag::BUFFER_BYTES / 1024,
            (braco_bag::BUFFER_BYTES as f64 / record).ceil(),
        );
    }
    if lost.messages > 0 {
        eprintln!("  {} whole messages on channels the file never declared, dropped", lost.messages);
    }
    if let Some(why) = &lost.damage {
        eprintln!("  the file is damaged inside (the reading stopped there, and what follows is lost): {why}");
    }
    if let Some(broken) = &r.broken {
        eprintln!("the bag as it was is kept as {}", broken.display());
    }
    Ok(())
}

/// About how many messages a bag would have held over the time it lost, at its mean rate.
fn estimate(kept: &braco_bag::Stats, until_ns: u64) -> u64 {
    let Some(first) = kept.first_ns else { return 0 };
    let span = (kept.last_ns - first) as f64;
    if span <= 0.0 {
        return 0;
    }
    (kept.messages as f64 / span * (until_ns - kept.last_ns) as f64).round() as u64
}

/// `HH:MM:SS.mmm` UTC of a time in ns since the Unix epoch.
fn time_of_day(ns: u64) -> String {
    let ms = ns / 1_000_000;
    let (s, ms) = (ms / 1000, ms % 1000);
    format!("{:02}:{:02}:{:02}.{ms:03} UTC", s / 3600 % 24, s / 60 % 60, s % 60)
}

fn write_sample(writer: &mut braco_bag::Writer, sample: &zenoh::sample::Sample) -> Result<(), braco_bag::Error> {
    writer.write(sample.key_expr().as_str(), &sample.encoding().to_string(), &sample.payload().to_bytes(), now_ns())
}

/// A message read from the bag, owned, on its way to the publishing loop.
struct Read {
    topic: String,
    type_name: String,
    encoding: String,
    log_time: u64,
    data: Vec<u8>,
}

/// Why a topic's messages were not replayed, and how many.
#[derive(Default)]
struct Skipped {
    reason: String,
    count: u64,
}

pub(super) async fn replay(args: ReplayArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.rate > 0.0 && args.rate.is_finite(), "--rate must be positive");
    let maps = parse_maps(&args.maps)?;
    let only = match &args.only {
        Some(k) => Some(zenoh::key_expr::KeyExpr::try_from(k.as_str()).map_err(|e| anyhow::anyhow!("--only `{k}`: {e}"))?),
        None => None,
    };
    if let Some(ns) = &args.namespace {
        braco_msgs::validate_name(ns.trim_matches('/')).with_context(|| format!("--namespace `{ns}`"))?;
    }
    let bag = braco_bag::open(&args.file)?;
    let unfinished: Vec<PathBuf> = bag.unfinished().into_iter().map(|p| p.to_path_buf()).collect();
    for file in &unfinished {
        eprintln!(
            "{} was not closed by its recorder (killed, out of power or out of disk: no summary at its end); what is whole is replayed. `braco record --recover {}` mends it",
            file.display(),
            args.file.display()
        );
    }
    if args.info {
        return info(&args, &bag, &maps);
    }
    let kind = bag.kind;
    let recorded_ns = bag.namespace.clone();
    let session = args.connect.open().await?;

    // The file is read on a thread of its own, into a bounded queue: the loop below keeps
    // the timing and publishes.
    let (tx, mut rx) = tokio::sync::mpsc::channel::<Read>(1024);
    let reader = tokio::task::spawn_blocking(move || {
        bag.for_each(|m| {
            let read = Read {
                topic: m.topic.to_string(),
                type_name: m.type_name.to_string(),
                encoding: m.encoding.to_string(),
                log_time: m.log_time,
                data: m.data.to_vec(),
            };
            if tx.blocking_send(read).is_err() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
    });

    // Where each topic goes, worked out at its first message, with its publishers.
    let mut routes: HashMap<String, Route> = HashMap::new();
    let mut skipped: BTreeMap<String, Skipped> = BTreeMap::new();
    let mut tf = braco_ros2::TfTree::new();
    let mut first: Option<u64> = None;
    let mut start = Instant::now();
    let (mut count, mut goals) = (0u64, 0u64);
    let stop = braco_runtime::shutdown_signal();
    tokio::pin!(stop);
    loop {
        let m = tokio::select! {
            m = rx.recv() => match m { Some(m) => m, None => break },
            _ = &mut stop => break,
        };
        if !routes.contains_key(&m.topic) {
            let r = route(&m.topic, &maps, recorded_ns.as_deref(), args.namespace.as_deref(), only.as_ref());
            routes.insert(m.topic.clone(), r);
        }
        let Some(Route { key, kept: true, as_goals, publishers }) = routes.get_mut(&m.topic) else { continue };
        let (encoding, payload) = if kind == braco_bag::Kind::Braco {
            (m.encoding, m.data)
        } else {
            let mut skip = |reason: String| {
                let s = skipped.entry(m.topic.clone()).or_default();
                if s.count == 0 {
                    eprintln!("  {}: {reason}", m.topic);
                    s.reason = reason;
                }
                s.count += 1;
            };
            if !braco_ros2::is_mapped(&m.type_name, &m.encoding) {
                skip(format!("skipped: braco does not map {} ({})", display_type(&m.type_name), m.encoding));
                continue;
            }
            match braco_ros2::decode(&m.type_name, &m.encoding, &m.data) {
                Ok(Decoded::Tf(transforms)) => {
                    let poses = tf.update(&transforms);
                    (Wire::Postcard.encoding(braco_msgs::LinkPoses::TYPE), poses.encode(Wire::Postcard))
                }
                Ok(Decoded::JointState(js)) if *as_goals => {
                    goals += 1;
                    let goal = JointGoal { id: format!("replay-{goals}"), name: js.name, position: js.position, duration: None };
                    (Wire::Postcard.encoding(JointGoal::TYPE), goal.encode(Wire::Postcard))
                }
                Ok(decoded) => match decoded.into_zenoh() {
                    Some(p) => p,
                    None => continue,
                },
                Err(e) => {
                    skip(format!("a message that does not decode, skipped: {e}"));
                    continue;
                }
            }
        };
        let publisher = match publishers.entry(encoding) {
            std::collections::hash_map::Entry::Occupied(p) => p.into_mut(),
            std::collections::hash_map::Entry::Vacant(v) => {
                let p = session
                    .declare_publisher(key.clone())
                    .encoding(zenoh::bytes::Encoding::from(v.key().clone()))
                    .await
                    .map_err(|e| anyhow::anyhow!("publishing on `{key}`: {e}"))?;
                v.insert(p)
            }
        };
        if first.is_none() {
            // A session that has just opened may not know its peers' subscribers yet: before
            // the clock starts, give the first key up to a second to show one.
            braco_runtime::wait_for_subscriber(publisher, FIRST_SUBSCRIBER_WAIT).await;
            start = Instant::now();
        }
        let t0 = *first.get_or_insert(m.log_time);
        let due = start + Duration::from_nanos((m.log_time.saturating_sub(t0) as f64 / args.rate) as u64);
        tokio::select! {
            _ = tokio::time::sleep_until(due.into()) => {}
            _ = &mut stop => break,
        }
        publisher.put(payload).await.map_err(|e| anyhow::anyhow!("publishing on `{key}`: {e}"))?;
        count += 1;
    }
    drop(rx);
    let read = reader.await.context("the bag's reader stopped")?;
    eprintln!("replayed {count} messages from {} in {:.1} s", args.file.display(), start.elapsed().as_secs_f64());
    for (topic, s) in &skipped {
        eprintln!("  {topic}: {} messages not replayed ({})", s.count, s.reason);
    }
    drop(routes);
    braco_runtime::close(&session).await;
    read.map(|_| ()).map_err(|e| {
        let hint = if unfinished.is_empty() {
            String::new()
        } else {
            format!(" (`braco record --recover {}` mends an unfinished bag)", args.file.display())
        };
        anyhow::anyhow!("{e}; the messages before it were replayed{hint}")
    })
}

/// `braco replay BAG --info`: each topic, its type and count, and where it would go.
fn info(args: &ReplayArgs, bag: &braco_bag::Bag, maps: &HashMap<String, String>) -> anyhow::Result<()> {
    struct Topic {
        type_name: String,
        encoding: String,
        count: u64,
    }
    let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
    let (mut first, mut last) = (u64::MAX, 0u64);
    let read = bag.for_each(|m| {
        let t = topics.entry(m.topic.to_string()).or_insert_with(|| Topic {
            type_name: m.type_name.to_string(),
            encoding: m.encoding.to_string(),
            count: 0,
        });
        t.count += 1;
        (first, last) = (first.min(m.log_time), last.max(m.log_time));
        ControlFlow::Continue(())
    });
    let kind = match bag.kind {
        braco_bag::Kind::Ros2Mcap => "rosbag2 MCAP",
        braco_bag::Kind::Ros2Sqlite => "rosbag2 sqlite3",
        braco_bag::Kind::Braco => "braco's own MCAP",
    };
    let total: u64 = topics.values().map(|t| t.count).sum();
    let seconds = if total > 0 { (last - first) as f64 / 1e9 } else { 0.0 };
    println!("{}: {kind}, {} topics, {total} messages over {seconds:.1} s", bag.file().display(), topics.len());
    if let Some(ns) = &bag.namespace {
        println!("recorded by braco from namespace {ns}");
    }
    let width = topics.keys().map(|k| k.len()).max().unwrap_or(0);
    let type_width = topics.values().map(|t| t.type_name.len().max(t.encoding.len())).max().unwrap_or(0);
    for (topic, t) in &topics {
        let Route { key, as_goals, .. } = route(topic, maps, bag.namespace.as_deref(), args.namespace.as_deref(), None);
        let (shown, to) = if bag.kind == braco_bag::Kind::Braco {
            (t.encoding.as_str(), format!("-> {key}"))
        } else if braco_ros2::is_mapped(&t.type_name, &t.encoding) {
            let goal = as_goals && t.type_name.ends_with("JointState");
            (t.type_name.as_str(), format!("-> {key}{}", if goal { " (as FK goals)" } else { "" }))
        } else {
            (display_type(&t.type_name), "not mapped: skipped".to_string())
        };
        println!("  {topic:width$}  {shown:type_width$}  {:>7}  {to}", t.count);
    }
    read.map(|_| ()).map_err(|e| anyhow::anyhow!("{e}"))
}

/// `--map FROM=TO` pairs, by bag topic without its leading `/`.
fn parse_maps(maps: &[String]) -> anyhow::Result<HashMap<String, String>> {
    let mut out = HashMap::new();
    for m in maps {
        let (from, to) = m.split_once('=').with_context(|| format!("--map `{m}`: write TOPIC=KEY, as /joint_states=joint_states"))?;
        let to = to.trim_matches('/');
        braco_msgs::validate_name(to).with_context(|| format!("--map `{m}`: the key `{to}`"))?;
        out.insert(from.trim_start_matches('/').to_string(), to.to_string());
    }
    Ok(out)
}

/// Where a bag topic goes.
struct Route {
    /// The key it is replayed on.
    key: String,
    /// Whether `--only` keeps it.
    kept: bool,
    /// Whether the key carries FK goals, which its joint states then become.
    as_goals: bool,
    /// Declared once per encoding, as a recorded node did.
    publishers: HashMap<String, zenoh::pubsub::Publisher<'static>>,
}

fn route(
    topic: &str,
    maps: &HashMap<String, String>,
    recorded: Option<&str>,
    namespace: Option<&str>,
    only: Option<&zenoh::key_expr::KeyExpr<'_>>,
) -> Route {
    let key = key_of(topic, maps, recorded, namespace);
    let kept = only.is_none_or(|o| zenoh::key_expr::KeyExpr::try_from(key.as_str()).is_ok_and(|k| o.intersects(&k)));
    let as_goals = braco_msgs::registry::type_of_key(&key, &serde_json::Value::Null) == Some(JointGoal::TYPE);
    Route { key, kept, as_goals, publishers: HashMap::new() }
}

/// The key a bag topic is replayed on.
fn key_of(topic: &str, maps: &HashMap<String, String>, recorded: Option<&str>, namespace: Option<&str>) -> String {
    let topic = topic.trim_start_matches('/');
    // A bag's topic is data: under a namespace when it names a valid one, else as it is.
    let under = |ns: Option<&str>, rest: &str| match ns.and_then(|n| braco_msgs::Namespace::new(n).ok()) {
        Some(ns) => ns.join_name(rest).unwrap_or_else(|_| rest.to_string()),
        None => rest.to_string(),
    };
    if let Some(to) = maps.get(topic) {
        return under(namespace, to);
    }
    match (recorded, namespace) {
        (Some(from), Some(_)) => match topic.strip_prefix(from).and_then(|r| r.strip_prefix('/')) {
            Some(rest) => under(namespace, rest),
            None => topic.to_string(),
        },
        (None, Some(_)) => under(namespace, topic),
        _ => topic.to_string(),
    }
}

fn display_type(t: &str) -> &str {
    if t.is_empty() {
        "a channel without a schema"
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_go_under_the_namespace_asked_for() {
        let maps = parse_maps(&["/robot/joint_states=fk/goal".into()]).unwrap();
        // braco's own recording of arm_model, replayed under copy.
        assert_eq!(key_of("/arm_model/joint_states", &maps, Some("arm_model"), Some("copy")), "copy/joint_states");
        assert_eq!(key_of("/arm_model/joint_states", &maps, Some("arm_model"), None), "arm_model/joint_states");
        // A ROS bag: its topics under the namespace, or mapped.
        assert_eq!(key_of("/joint_states", &maps, None, Some("arm_model")), "arm_model/joint_states");
        assert_eq!(key_of("/robot/joint_states", &maps, None, Some("arm_model")), "arm_model/fk/goal");
        assert_eq!(key_of("/robot/joint_states", &maps, None, None), "fk/goal");
        assert!(parse_maps(&["no_equals".into()]).is_err());
        assert!(parse_maps(&["/a=b/**".into()]).is_err());
    }
}
