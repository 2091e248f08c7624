//! Writing a recording: Zenoh samples in, a bag out.

use std::{
    borrow::Cow,
    collections::{BTreeMap, HashMap},
    fs::File,
    io::{BufWriter, Seek, SeekFrom, Write},
    path::{Path, PathBuf},
};

use braco_msgs::registry;

use crate::{
    metadata::{self, Stats, TopicStats},
    Error, Format, NAMESPACE_METADATA,
};

/// The longest a chunk stays open, in ns of log time: a recorder that dies (killed, out of
/// power, out of disk) loses at most the messages of its open chunk, so at most this much.
/// [`Writer::flush`] closes it sooner; [`crate::recover`] keeps the open chunk's whole records.
pub const CHUNK_SECONDS_NS: u64 = 1_000_000_000;

/// The largest a chunk grows before it is closed, in bytes of message records (1 MiB).
pub const CHUNK_BYTES: u64 = 1 << 20;

/// Bytes the writer holds before they go to the file: what a killed recorder loses at most
/// (the open chunk's records before them are on the file, and `recover` keeps them).
pub const BUFFER_BYTES: usize = 8 * 1024;

/// The file under the MCAP writer: buffered, and a flush goes down to the disk (`fsync` of
/// its data), so a closed chunk survives a power cut as well as a killed process.
pub(crate) struct Durable(pub(crate) BufWriter<File>);

impl Write for Durable {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()?;
        self.0.get_ref().sync_data()
    }
}

impl Seek for Durable {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

/// What a channel carries.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// braco's format: the payload as it came, under its Zenoh encoding.
    Raw,
    /// A braco type, as its ROS 2 type.
    Typed(&'static str),
    /// A payload braco could not type.
    Untyped,
}

/// A recording being written.
pub struct Writer {
    mcap: mcap::Writer<Durable>,
    /// Log time of the first message in the open chunk, if one is open.
    chunk_opened_ns: Option<u64>,
    format: Format,
    namespace: String,
    /// The `.mcap` file, and the rosbag2 folder it is in, if any.
    file: PathBuf,
    folder: Option<PathBuf>,
    /// The channels of each key, one per braco type (or Zenoh encoding in braco's format).
    channels: HashMap<String, Vec<Channel>>,
    schemas: HashMap<String, u16>,
    stats: Stats,
}

impl std::fmt::Debug for Writer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Writer").finish_non_exhaustive()
    }
}

/// A channel written to.
struct Channel {
    /// The braco type, [`braco_ros2::UNTYPED`], or the Zenoh encoding in braco's format.
    kind: String,
    id: u16,
    /// Its topic (`/arm_model/joint_states`, or the key in braco's format).
    topic: String,
    /// Messages written to it so far: the last one's sequence number.
    sequence: u32,
}

impl Writer {
    /// Starts a recording of `namespace` at `path`: a file if it ends in `.mcap` (which must
    /// not exist yet), else a folder (`<path>/<name>_0.mcap` and, at the end of a ROS 2 one,
    /// `metadata.yaml`), which must not exist yet or be empty. A recording is never overwritten.
    pub fn create(path: &Path, format: Format, namespace: &str) -> Result<Writer, Error> {
        let (file, folder) = if path.extension().is_some_and(|e| e == "mcap") {
            if path.exists() {
                return Err(Error::Exists(path.to_path_buf()));
            }
            (path.to_path_buf(), None)
        } else {
            if path.exists() {
                let empty = std::fs::read_dir(path).map(|mut d| d.next().is_none()).unwrap_or(false);
                if !empty {
                    return Err(Error::Exists(path.to_path_buf()));
                }
            }
            std::fs::create_dir_all(path).map_err(|e| Error::io(path, e))?;
            let name = path.file_name().map_or("bag".into(), |n| n.to_string_lossy().into_owned());
            (path.join(format!("{name}_0.mcap")), Some(path.to_path_buf()))
        };
        let out = File::create(&file).map_err(|e| Error::io(&file, e))?;
        let profile = match format {
            Format::Ros2 => "ros2",
            Format::Braco => "braco",
        };
        let mcap_err = |e: mcap::McapError| Error::Mcap { file: file.clone(), reason: crate::why(&e) };
        let mut mcap = mcap::WriteOptions::new()
            .compression(None)
            .chunk_size(Some(CHUNK_BYTES))
            .profile(profile)
            .library(concat!("braco ", env!("CARGO_PKG_VERSION")))
            .create(Durable(BufWriter::with_capacity(BUFFER_BYTES, out)))
            .map_err(mcap_err)?;
        mcap.write_metadata(&mcap::records::Metadata {
            name: NAMESPACE_METADATA.into(),
            metadata: BTreeMap::from([("namespace".to_string(), namespace.to_string())]),
        })
        .map_err(mcap_err)?;
        Ok(Writer {
            mcap,
            chunk_opened_ns: None,
            format,
            namespace: namespace.to_string(),
            file,
            folder,
            channels: HashMap::new(),
            schemas: HashMap::new(),
            stats: Stats::default(),
        })
    }

    /// The `.mcap` file being written.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// What has been written so far.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Writes one sample of `key`, `log_time` ns since the Unix epoch (when it arrived).
    ///
    /// In the ROS 2 format the payload is converted ([`braco_ros2`]); one that does not decode
    /// as its type, or has none braco knows, is kept untyped and named in
    /// [`Stats::untyped`]. Only a failure to write the file is an error.
    pub fn write(&mut self, key: &str, encoding: &str, payload: &[u8], log_time: u64) -> Result<(), Error> {
        let (kind, data) = match self.format {
            Format::Braco => (Kind::Raw, Cow::Borrowed(payload)),
            Format::Ros2 => {
                let converted = self
                    .braco_type(key, encoding, payload)
                    .and_then(|t| braco_ros2::encode(t, payload, Some(encoding)).map(|d| (t, d)).map_err(|e| format!("not a {t}: {e}")));
                match converted {
                    Ok((t, data)) => (Kind::Typed(t), Cow::Owned(data)),
                    Err(why) => {
                        self.stats.untyped.entry(key.to_string()).or_insert(why);
                        (Kind::Untyped, Cow::Owned(braco_ros2::encode_untyped(payload, encoding)))
                    }
                }
            }
        };
        let (channel_id, sequence) = self.next_on_channel(key, kind, encoding)?;
        let header = mcap::records::MessageHeader { channel_id, sequence, log_time, publish_time: log_time };
        self.mcap.write_to_known_channel(&header, &data).map_err(|e| self.mcap_err(crate::why(&e)))?;
        let stats = &mut self.stats;
        stats.messages += 1;
        stats.bytes += data.len() as u64;
        stats.first_ns.get_or_insert(log_time);
        stats.last_ns = stats.last_ns.max(log_time);
        let opened = *self.chunk_opened_ns.get_or_insert(log_time);
        if log_time.saturating_sub(opened) >= CHUNK_SECONDS_NS {
            self.flush()?;
        }
        Ok(())
    }

    /// Closes the open chunk and puts it on the disk (`fsync`): everything written so far
    /// survives whatever happens to this process next. `braco record` calls it every second,
    /// and [`Writer::write`] when the open chunk is a second old.
    pub fn flush(&mut self) -> Result<(), Error> {
        if self.chunk_opened_ns.take().is_some() {
            self.mcap.flush().map_err(|e| self.mcap_err(crate::why(&e)))?;
        }
        Ok(())
    }

    /// The braco type of a sample: the one its encoding names, else the one its key carries
    /// (for a script's plain JSON).
    fn braco_type(&self, key: &str, encoding: &str, payload: &[u8]) -> Result<&'static str, String> {
        if let Some(named) = registry::schema_of(encoding) {
            return braco_msgs::MESSAGE_TYPES
                .iter()
                .find(|t| **t == named)
                .copied()
                .ok_or_else(|| format!("its encoding names `{named}`, which is not a braco type"));
        }
        let json: serde_json::Value = std::str::from_utf8(payload)
            .ok()
            .and_then(|t| serde_json::from_str(t).ok())
            .ok_or_else(|| format!("{} bytes in `{encoding}` that name no type and are not JSON", payload.len()))?;
        let relative = key.strip_prefix(&self.namespace).and_then(|k| k.strip_prefix('/')).unwrap_or(key);
        registry::type_of_key(relative, &json).ok_or_else(|| format!("JSON on a key that is not braco's (`{relative}`)"))
    }

    /// The channel of `key` for messages of `kind` (added with its schema the first time),
    /// counted for one more message: its id and the message's sequence number.
    fn next_on_channel(&mut self, key: &str, kind: Kind, encoding: &str) -> Result<(u16, u32), Error> {
        let kind_name = match kind {
            Kind::Raw => encoding,
            Kind::Typed(t) => t,
            Kind::Untyped => braco_ros2::UNTYPED,
        };
        let index = match self.channels.get(key).and_then(|list| list.iter().position(|c| c.kind == kind_name)) {
            Some(i) => i,
            None => {
                let c = self.add_channel(key, kind, kind_name, encoding)?;
                let list = self.channels.entry(key.to_string()).or_default();
                list.push(c);
                list.len() - 1
            }
        };
        let Some(channel) = self.channels.get_mut(key).and_then(|list| list.get_mut(index)) else {
            return Err(self.mcap_err(format!("the channel of `{key}` is missing from the writer's list")));
        };
        channel.sequence += 1;
        if let Some(t) = self.stats.topics.get_mut(&channel.topic) {
            t.count += 1;
        }
        Ok((channel.id, channel.sequence))
    }

    /// Adds the channel of `key` for `kind`, its schema first if the file has none yet.
    fn add_channel(&mut self, key: &str, kind: Kind, kind_name: &str, encoding: &str) -> Result<Channel, Error> {
        let topic = match self.format {
            Format::Braco => key.to_string(),
            Format::Ros2 => format!("/{key}"),
        };
        let schema = match kind {
            Kind::Raw => None,
            Kind::Typed(t) => Some(braco_ros2::schema(t).map_err(|e| self.mcap_err(e.to_string()))?),
            Kind::Untyped => Some(braco_ros2::untyped_schema()),
        };
        let (schema_id, message_encoding, mut metadata) = match &schema {
            None => {
                let mut meta = BTreeMap::new();
                if let Some(t) = registry::schema_of(encoding) {
                    meta.insert("braco_type".to_string(), t.to_string());
                }
                (0, encoding.to_string(), meta)
            }
            Some(s) => {
                let id = match self.schemas.get(&s.name) {
                    Some(id) => *id,
                    None => {
                        let id = self.mcap.add_schema(&s.name, s.encoding, s.data.as_bytes()).map_err(|e| self.mcap_err(crate::why(&e)))?;
                        self.schemas.insert(s.name.clone(), id);
                        id
                    }
                };
                (id, s.message_encoding.to_string(), BTreeMap::new())
            }
        };
        if schema.is_some() {
            // rosbag2 writes each channel's QoS; empty means the reader's default.
            metadata.insert("offered_qos_profiles".to_string(), String::new());
        }
        let id = self.mcap.add_channel(schema_id, &topic, &message_encoding, &metadata).map_err(|e| self.mcap_err(crate::why(&e)))?;
        let type_name = schema.map_or(encoding.to_string(), |s| s.name);
        self.stats.topics.entry(topic.clone()).or_insert(TopicStats { type_name, serialization_format: message_encoding, count: 0 });
        Ok(Channel { kind: kind_name.to_string(), id, topic, sequence: 0 })
    }

    fn mcap_err(&self, reason: String) -> Error {
        Error::Mcap { file: self.file.clone(), reason }
    }

    /// Ends the file (its summary and index), and writes `metadata.yaml` for a folder in the
    /// ROS 2 format (braco's own format is not a rosbag2 bag, and does not claim to be).
    pub fn finish(mut self) -> Result<Stats, Error> {
        self.mcap.finish().map_err(|e| self.mcap_err(crate::why(&e)))?;
        if let (Some(folder), Format::Ros2) = (&self.folder, self.format) {
            let file_name = self.file.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
            let yaml = metadata::to_yaml(&self.stats, &file_name, &self.namespace);
            let path = folder.join("metadata.yaml");
            std::fs::write(&path, yaml).map_err(|e| Error::io(&path, e))?;
        }
        Ok(self.stats)
    }
}
