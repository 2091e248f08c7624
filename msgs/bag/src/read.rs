//! Reading a bag: rosbag2 (a folder with `metadata.yaml`, an `.mcap` or a `.db3` file) or
//! braco's own MCAP, message by message in the order they were logged.

use std::{
    collections::{BTreeMap, HashMap},
    ops::ControlFlow,
    path::{Path, PathBuf},
};

use crate::{metadata, Error, NAMESPACE_METADATA};

/// One message of a bag.
#[derive(Debug, Clone, Copy)]
pub struct BagMessage<'a> {
    /// The topic (`/joint_states`) or, in braco's format, the Zenoh key.
    pub topic: &'a str,
    /// The ROS 2 type (`sensor_msgs/msg/JointState`); empty in braco's format.
    pub type_name: &'a str,
    /// `cdr`, or in braco's format the Zenoh encoding (`application/postcard;JointState`).
    pub encoding: &'a str,
    /// ns since the Unix epoch, when it was recorded.
    pub log_time: u64,
    /// The message's bytes.
    pub data: &'a [u8],
}

/// Which kind of bag it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// rosbag2 MCAP (profile `ros2`), or an MCAP of no profile read by its channels' encodings.
    Ros2Mcap,
    /// rosbag2 sqlite3.
    Ros2Sqlite,
    /// braco's own MCAP (profile `braco`): Zenoh payloads under their encodings.
    Braco,
}

/// An opened bag: one storage file, or the files of a split rosbag2 folder, in order.
pub struct Bag {
    /// Its kind.
    pub kind: Kind,
    /// The namespace braco recorded, if braco wrote it.
    pub namespace: Option<String>,
    parts: Vec<(PathBuf, Storage)>,
}

impl std::fmt::Debug for Bag {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let files: Vec<_> = self.parts.iter().map(|(p, _)| p).collect();
        f.debug_struct("Bag").field("files", &files).field("kind", &self.kind).field("namespace", &self.namespace).finish()
    }
}

enum Storage {
    /// Read as a stream from the file, a buffer at a time: a bag of any length.
    Mcap,
    Sqlite(rusqlite::Connection),
}

/// Opens `path`: a rosbag2 folder (its `metadata.yaml` names the storage file), an `.mcap`
/// file, or a `.db3` file. An MCAP of another profile (`ros1`) is refused by name.
pub fn open(path: &Path) -> Result<Bag, Error> {
    let files = if path.is_dir() { storage_in_folder(path)? } else { vec![path.to_path_buf()] };
    let mut parts = Vec::new();
    let (mut kind, mut namespace) = (Kind::Ros2Mcap, None);
    for (n, file) in files.into_iter().enumerate() {
        let (k, ns, storage) = open_storage(&file)?;
        if n == 0 {
            (kind, namespace) = (k, ns);
        }
        parts.push((file, storage));
    }
    Ok(Bag { kind, namespace, parts })
}

fn open_storage(file: &Path) -> Result<(Kind, Option<String>, Storage), Error> {
    let file = file.to_path_buf();
    let head = read_head(&file)?;
    if head.starts_with(mcap::MAGIC) {
        let (profile, namespace) = mcap_head(&file)?;
        let kind = match profile.as_str() {
            "ros2" | "" => Kind::Ros2Mcap,
            "braco" => Kind::Braco,
            other => return Err(Error::Profile { file, profile: other.to_string() }),
        };
        return Ok((kind, namespace, Storage::Mcap));
    }
    if head.starts_with(b"SQLite format 3\0") {
        let db = rusqlite::Connection::open_with_flags(&file, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
            .map_err(|e| Error::Sqlite { file: file.clone(), reason: e.to_string() })?;
        return Ok((Kind::Ros2Sqlite, None, Storage::Sqlite(db)));
    }
    Err(Error::NotABag(file))
}

impl Bag {
    /// The (first) storage file.
    pub fn file(&self) -> &Path {
        self.parts.first().map_or(Path::new(""), |(p, _)| p)
    }

    /// The MCAP files of the bag that were never closed (no end magic: the recorder stopped
    /// before it wrote the summary), which `braco record --recover` mends.
    pub fn unfinished(&self) -> Vec<&Path> {
        self.parts
            .iter()
            .filter(|(file, storage)| matches!(storage, Storage::Mcap) && !ends_with_magic(file))
            .map(|(f, _)| f.as_path())
            .collect()
    }

    /// Calls `each` with every message in log order, until it breaks. A damaged or truncated
    /// file stops the reading with [`Error::Damaged`] after the messages before the damage.
    pub fn for_each(&self, mut each: impl FnMut(BagMessage<'_>) -> ControlFlow<()>) -> Result<u64, Error> {
        let mut count = 0u64;
        for (file, storage) in &self.parts {
            if read_part(file, storage, &mut count, &mut each)?.is_break() {
                break;
            }
        }
        Ok(count)
    }
}

/// Reads one storage file into `each`; `Break` when `each` asked to stop.
fn read_part(
    file: &Path,
    storage: &Storage,
    count: &mut u64,
    each: &mut impl FnMut(BagMessage<'_>) -> ControlFlow<()>,
) -> Result<ControlFlow<()>, Error> {
    let damaged = |after: u64, reason: String| Error::Damaged { file: file.to_path_buf(), after, reason };
    match storage {
        Storage::Mcap => {
            let mut channels: HashMap<u16, (String, String, u16)> = HashMap::new();
            let mut schemas: HashMap<u16, String> = HashMap::new();
            let flow = stream_mcap(file, |record| {
                match record {
                    mcap::records::Record::Schema { header, .. } => {
                        schemas.insert(header.id, header.name);
                    }
                    mcap::records::Record::Channel(c) => {
                        channels.insert(c.id, (c.topic, c.message_encoding, c.schema_id));
                    }
                    mcap::records::Record::Message { header, data } => {
                        let Some((topic, encoding, schema_id)) = channels.get(&header.channel_id) else {
                            return Err(format!("a message on channel {}, which the file never declared", header.channel_id));
                        };
                        let type_name = schemas.get(schema_id).map_or("", String::as_str);
                        *count += 1;
                        let m = BagMessage { topic, type_name, encoding, log_time: header.log_time, data: &data };
                        return Ok(each(m));
                    }
                    _ => {}
                }
                Ok(ControlFlow::Continue(()))
            })
            .map_err(|reason| damaged(*count, reason))?;
            return Ok(flow);
        }
        Storage::Sqlite(db) => {
            let sqlite_err = |e: rusqlite::Error| Error::Sqlite { file: file.to_path_buf(), reason: e.to_string() };
            let mut topics: BTreeMap<i64, (String, String, String)> = BTreeMap::new();
            let mut query = db.prepare("SELECT id, name, type, serialization_format FROM topics").map_err(sqlite_err)?;
            let rows = query.query_map([], |r| Ok((r.get(0)?, (r.get(1)?, r.get(2)?, r.get(3)?)))).map_err(sqlite_err)?;
            for row in rows {
                let (id, t) = row.map_err(sqlite_err)?;
                topics.insert(id, t);
            }
            let mut query = db.prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id").map_err(sqlite_err)?;
            let mut rows = query.query([]).map_err(sqlite_err)?;
            loop {
                let row = match rows.next() {
                    Ok(Some(row)) => row,
                    Ok(None) => break,
                    Err(e) => return Err(damaged(*count, e.to_string())),
                };
                let read = (|| -> rusqlite::Result<(i64, i64, Vec<u8>)> { Ok((row.get(0)?, row.get(1)?, row.get(2)?)) })();
                let (topic_id, timestamp, data) = read.map_err(|e| damaged(*count, e.to_string()))?;
                let Some((topic, type_name, encoding)) = topics.get(&topic_id) else {
                    let reason = format!("a message of topic id {topic_id}, which the topics table does not have");
                    return Err(damaged(*count, reason));
                };
                *count += 1;
                let m = BagMessage { topic, type_name, encoding, log_time: timestamp.max(0) as u64, data: &data };
                if each(m).is_break() {
                    return Ok(ControlFlow::Break(()));
                }
            }
        }
    }
    Ok(ControlFlow::Continue(()))
}

/// The storage files a rosbag2 folder's `metadata.yaml` names; without one (braco's own
/// format, or a bag that lost it), the folder's `.mcap` and `.db3` files by name.
fn storage_in_folder(folder: &Path) -> Result<Vec<PathBuf>, Error> {
    let path = folder.join("metadata.yaml");
    if !path.exists() {
        let files = storage_files(folder)?;
        if files.is_empty() {
            let reason = "no metadata.yaml, and no .mcap or .db3 file: not a bag folder".into();
            return Err(Error::Metadata { file: path, reason });
        }
        return Ok(files);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let info = metadata::read(&text).map_err(|reason| Error::Metadata { file: path.clone(), reason })?;
    if !info.compression_format.is_empty() && info.compression_mode.eq_ignore_ascii_case("file") {
        return Err(Error::Metadata {
            file: path,
            reason: format!(
                "the bag's files are compressed whole ({}); decompress them first (ros2 bag decompress)",
                info.compression_format
            ),
        });
    }
    if info.relative_file_paths.is_empty() {
        let reason = "relative_file_paths is empty: the bag has no storage file".into();
        return Err(Error::Metadata { file: path, reason });
    }
    Ok(info.relative_file_paths.iter().map(|f| folder.join(f)).collect())
}

fn ends_with_magic(file: &Path) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    let mut tail = [0u8; 8];
    std::fs::File::open(file)
        .and_then(|mut f| {
            f.seek(SeekFrom::End(-(tail.len() as i64)))?;
            f.read_exact(&mut tail)
        })
        .is_ok_and(|()| tail == *mcap::MAGIC)
}

/// The folder's `.mcap` and `.db3` files, by name.
pub(crate) fn storage_files(folder: &Path) -> Result<Vec<PathBuf>, Error> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
        .map_err(|e| Error::io(folder, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap" || x == "db3"))
        .collect();
    files.sort();
    Ok(files)
}

fn read_head(file: &Path) -> Result<Vec<u8>, Error> {
    use std::io::Read;
    let mut head = vec![0u8; 16];
    let mut f = std::fs::File::open(file).map_err(|e| Error::io(file, e))?;
    let n = f.read(&mut head).map_err(|e| Error::io(file, e))?;
    head.truncate(n);
    Ok(head)
}

/// Reads an MCAP file record by record, a buffer at a time (chunks decompressed), into
/// `each`, until it breaks (then `Break`). Fails with why, when a record does not parse,
/// the file ends inside one (truncated), or it cannot be read.
fn stream_mcap(
    file: &Path,
    each: impl FnMut(mcap::records::Record<'_>) -> Result<ControlFlow<()>, String>,
) -> Result<ControlFlow<()>, String> {
    let f = std::fs::File::open(file).map_err(|e| e.to_string())?;
    stream_records(f, false, each)
}

/// Reads MCAP records from `from` (the file from its start magic on), a buffer at a time, into
/// `each`, until it breaks or fails; with `open_end`, the bytes may stop after any whole
/// record, with no footer or end magic (an unfinished file's whole part).
pub(crate) fn stream_records(
    mut from: impl std::io::Read,
    open_end: bool,
    mut each: impl FnMut(mcap::records::Record<'_>) -> Result<ControlFlow<()>, String>,
) -> Result<ControlFlow<()>, String> {
    use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let mut reader = LinearReader::new_with_options(LinearReaderOptions::default().with_skip_end_magic(open_end));
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| e.to_string())? {
            LinearReadEvent::ReadRequest(need) => {
                let read = from.read(reader.insert(need)).map_err(|e| format!("reading: {e}"))?;
                reader.notify_read(read);
            }
            LinearReadEvent::Record { opcode, data } => {
                let record = mcap::parse_record(opcode, data).map_err(|e| e.to_string())?;
                if each(record)?.is_break() {
                    return Ok(ControlFlow::Break(()));
                }
            }
        }
    }
    Ok(ControlFlow::Continue(()))
}

/// An MCAP file's profile, and the namespace braco wrote in its metadata, from the records
/// before its first message (where braco writes them).
fn mcap_head(file: &Path) -> Result<(String, Option<String>), Error> {
    let (mut profile, mut namespace) = (None, None);
    let read = stream_mcap(file, |record| {
        Ok(match record {
            mcap::records::Record::Header(h) => {
                profile = Some(h.profile);
                ControlFlow::Continue(())
            }
            mcap::records::Record::Metadata(m) if m.name == NAMESPACE_METADATA => {
                namespace = m.metadata.get("namespace").cloned();
                ControlFlow::Break(())
            }
            mcap::records::Record::Message { .. } => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        })
    });
    let damaged = |reason: String| Error::Damaged { file: file.to_path_buf(), after: 0, reason };
    // Where it stopped (at braco's metadata, or at the first message) does not matter here.
    if read.map_err(damaged)?.is_break() {
        tracing::trace!("{}: stopped at the first message", file.display());
    }
    let profile = profile.ok_or_else(|| damaged("it has no header record".into()))?;
    Ok((profile, namespace))
}
