//! Mending a bag whose recorder died before it closed it (killed, out of power, out of disk):
//! what `mcap recover` and `ros2 bag reindex` do.
//!
//! An unfinished MCAP file has its chunks, each closed at least every second
//! ([`crate::write::CHUNK_SECONDS_NS`]), then the chunk that was open, its length still the
//! placeholder the writer puts there (`u64::MAX`), and no summary, footer or end magic. Readers
//! that check the end (`rosbags`) refuse it. [`recover`] reads every whole chunk, then the open
//! chunk's whole records (braco writes its chunks uncompressed, straight to the file), and
//! writes a new bag of them with its summary, footer and, for a rosbag2 folder,
//! `metadata.yaml`.
//!
//! The MCAP records are read by the `mcap` crate; only the walk over the top-level records,
//! to find where the whole part ends, and the open chunk's header are read here by hand (the
//! crate's readers stop at the first record that does not fit in the file).

use std::{
    collections::{BTreeMap, BTreeSet},
    fs::File,
    io::{BufReader, Read, Seek, SeekFrom},
    ops::ControlFlow,
    path::{Path, PathBuf},
    time::UNIX_EPOCH,
};

use mcap::records::{op, Record};

use crate::{
    metadata::{self, Stats, TopicStats},
    read,
    write::{Durable, CHUNK_BYTES},
    Error, NAMESPACE_METADATA,
};

/// What [`recover`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// The bag that was mended: `None` when it was whole (it opens as it is; nothing written).
    pub mended: Option<PathBuf>,
    /// Where the bag as it was is kept, when it was mended in place (`BAG.broken`).
    pub broken: Option<PathBuf>,
    /// What the mended bag holds: messages by topic, and their time span.
    pub kept: Stats,
    /// What could not be kept.
    pub lost: Lost,
}

/// What an unfinished bag lost.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Lost {
    /// Bytes at the end of the file that are no whole record (a record cut short by the crash,
    /// a compressed chunk left open).
    pub bytes: u64,
    /// Whole messages dropped (on a channel the file never declared).
    pub messages: u64,
    /// The record the end of the file cut short is a message: one message lost for sure.
    pub cut_message: bool,
    /// When the file was last written, ns since the Unix epoch: what came after the last kept
    /// message and before this is lost, and so is anything the recorder still held in memory.
    pub last_write_ns: Option<u64>,
    /// Why the reading stopped before the end of the file, if a record in it is damaged.
    pub damage: Option<String>,
}

/// Mends the unfinished bag `bag` (a rosbag2 folder with one `.mcap`, or an `.mcap` file) into
/// `output` (which must not exist: a folder for a folder, a file for a file), or, without
/// one, in place: `bag` is renamed `BAG.broken` (kept) and the mended bag takes its name. A
/// whole bag (its footer there, and its `metadata.yaml` for a folder) is left as it is.
pub fn recover(bag: &Path, output: Option<&Path>) -> Result<Recovery, Error> {
    let folder = bag.is_dir();
    let file = if folder { storage_file(bag)? } else { bag.to_path_buf() };
    if !file.exists() {
        return Err(Error::io(&file, std::io::Error::new(std::io::ErrorKind::NotFound, "no such file")));
    }
    let scan = scan(&file)?;
    if scan.finished && (!folder || bag.join("metadata.yaml").exists()) {
        return Ok(Recovery { mended: None, broken: None, kept: Stats::default(), lost: Lost::default() });
    }
    let (input, out, broken) = match output {
        Some(o) => {
            if o.exists() {
                return Err(Error::Exists(o.to_path_buf()));
            }
            (bag.to_path_buf(), o.to_path_buf(), None)
        }
        None => {
            let mut name = bag.as_os_str().to_owned();
            name.push(".broken");
            let broken = PathBuf::from(name);
            if broken.exists() {
                return Err(Error::Exists(broken));
            }
            std::fs::rename(bag, &broken).map_err(|e| Error::io(bag, e))?;
            (broken.clone(), bag.to_path_buf(), Some(broken))
        }
    };
    let input_file = if folder { input.join(file.file_name().unwrap_or_default()) } else { input.clone() };
    let out_file = if folder { out.join(file.file_name().unwrap_or_default()) } else { out.clone() };
    let result = (|| {
        if folder {
            std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
        }
        let (kept, lost, profile, namespace) = copy_whole(&input_file, &out_file, &scan)?;
        if folder && profile == "ros2" {
            let name = out_file.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
            let path = out.join("metadata.yaml");
            std::fs::write(&path, metadata::to_yaml(&kept, &name, namespace.as_deref().unwrap_or(""))).map_err(|e| Error::io(&path, e))?;
        }
        Ok((kept, lost))
    })();
    match result {
        Ok((kept, lost)) => Ok(Recovery { mended: Some(out), broken, kept, lost }),
        Err(e) => {
            // Nothing half-made is left behind (what is not there need not be removed), and
            // an in-place bag gets its name back; if it cannot, the error says where it is.
            let half_made = if folder { std::fs::remove_dir_all(&out) } else { std::fs::remove_file(&out) };
            if let Some(why) = half_made.as_ref().err().filter(|w| w.kind() != std::io::ErrorKind::NotFound) {
                tracing::warn!("{}: the half-made bag could not be removed: {why}", out.display());
            }
            if broken.is_some() {
                if let Err(why) = std::fs::rename(&input, &out) {
                    let source = std::io::Error::other(format!(
                        "{e}; and the bag could not be given its name back ({why}): it is at {}",
                        input.display()
                    ));
                    return Err(Error::Io { file: out, source });
                }
            }
            Err(e)
        }
    }
}

/// The one `.mcap` of a rosbag2 folder.
fn storage_file(folder: &Path) -> Result<PathBuf, Error> {
    let files = read::storage_files(folder)?;
    match files.as_slice() {
        [one] if one.extension().is_some_and(|x| x == "mcap") => Ok(one.clone()),
        [one] => Err(Error::Metadata {
            file: one.clone(),
            reason: "an sqlite3 bag keeps its own journal and is not mended here; braco mends MCAP bags".into(),
        }),
        [] => Err(Error::Metadata { file: folder.to_path_buf(), reason: "no .mcap file in the folder: nothing to recover".into() }),
        many => Err(Error::Metadata {
            file: folder.to_path_buf(),
            reason: format!(
                "{} storage files; recover them one at a time: braco record --recover FOLDER/FILE.mcap -o NEW.mcap",
                many.len()
            ),
        }),
    }
}

/// Where an MCAP file's whole records end.
#[derive(Debug)]
struct Scan {
    /// Bytes from the start that are whole records (the data section, or all of it).
    whole_end: u64,
    /// The offset of the record cut short by the end of the file, and its opcode.
    cut: Option<(u64, u8)>,
    /// The file has its footer: it was closed.
    finished: bool,
    len: u64,
}

/// Walks the top-level records (opcode, length, body) to where they stop fitting in the file.
fn scan(file: &Path) -> Result<Scan, Error> {
    let io = |e| Error::io(file, e);
    let mut f = BufReader::new(File::open(file).map_err(io)?);
    let len = f.get_ref().metadata().map_err(io)?.len();
    let mut magic = [0u8; 8];
    if f.read_exact(&mut magic).is_err() || magic != *mcap::MAGIC {
        return Err(Error::NotABag(file.to_path_buf()));
    }
    let mut pos = magic.len() as u64;
    loop {
        let mut head = [0u8; 9];
        if len - pos < head.len() as u64 {
            let cut = (len > pos).then_some((pos, 0));
            return Ok(Scan { whole_end: pos, cut, finished: false, len });
        }
        f.read_exact(&mut head).map_err(io)?;
        let opcode = head[0];
        let body = u64::from_le_bytes(head[1..].try_into().unwrap_or_default());
        let end = (pos + head.len() as u64).checked_add(body).filter(|e| *e <= len);
        let Some(end) = end else {
            return Ok(Scan { whole_end: pos, cut: Some((pos, opcode)), finished: false, len });
        };
        match opcode {
            // The data section ends here; the summary after it repeats what came before.
            op::DATA_END => {
                let finished = has_footer(&mut f, end, len).map_err(io)?;
                return Ok(Scan { whole_end: end, cut: None, finished, len });
            }
            op::FOOTER => return Ok(Scan { whole_end: pos, cut: None, finished: true, len }),
            _ => {}
        }
        f.seek(SeekFrom::Start(end)).map_err(io)?;
        pos = end;
    }
}

/// Whether the file ends with its end magic, the footer before it.
fn has_footer(f: &mut BufReader<File>, data_end: u64, len: u64) -> std::io::Result<bool> {
    if len < data_end + 8 {
        return Ok(false);
    }
    f.seek(SeekFrom::Start(len - 8))?;
    let mut magic = [0u8; 8];
    f.read_exact(&mut magic)?;
    Ok(magic == *mcap::MAGIC)
}

/// The new file being written, and what went into it.
struct Copy {
    mcap: mcap::Writer<Durable>,
    file: PathBuf,
    schemas: BTreeMap<u16, String>,
    /// Channel id → its topic.
    channels: BTreeMap<u16, String>,
    added_schemas: BTreeSet<u16>,
    kept: Stats,
    lost: Lost,
    namespace: Option<String>,
}

impl Copy {
    fn err(&self, e: mcap::McapError) -> Error {
        Error::Mcap { file: self.file.clone(), reason: crate::why(&e) }
    }

    /// Writes one record read from the old file, if it is one the new file keeps.
    fn take(&mut self, record: Record<'_>) -> Result<(), Error> {
        match record {
            // A schema or channel seen again (the summary repeats them) is written once; a
            // channel whose schema was lost is not written, and its messages are counted lost.
            Record::Schema { header, data } if self.added_schemas.insert(header.id) => {
                self.mcap.add_schema_with_id(header.id, &header.name, &header.encoding, &data).map_err(|e| self.err(e))?;
                self.schemas.insert(header.id, header.name);
            }
            Record::Channel(c) if !self.channels.contains_key(&c.id) && (c.schema_id == 0 || self.added_schemas.contains(&c.schema_id)) => {
                self.mcap.add_channel_with_id(c.id, c.schema_id, &c.topic, &c.message_encoding, &c.metadata).map_err(|e| self.err(e))?;
                let type_name = self.schemas.get(&c.schema_id).cloned().unwrap_or_else(|| c.message_encoding.clone());
                let stats = TopicStats { type_name, serialization_format: c.message_encoding.clone(), count: 0 };
                self.kept.topics.entry(c.topic.clone()).or_insert(stats);
                self.channels.insert(c.id, c.topic);
            }
            Record::Message { header, data } => {
                let Some(topic) = self.channels.get(&header.channel_id) else {
                    self.lost.messages += 1;
                    return Ok(());
                };
                if let Some(t) = self.kept.topics.get_mut(topic) {
                    t.count += 1;
                }
                self.mcap.write_to_known_channel(&header, &data).map_err(|e| self.err(e))?;
                let kept = &mut self.kept;
                kept.messages += 1;
                kept.bytes += data.len() as u64;
                kept.first_ns = Some(kept.first_ns.map_or(header.log_time, |t| t.min(header.log_time)));
                kept.last_ns = kept.last_ns.max(header.log_time);
            }
            Record::Metadata(m) => {
                if m.name == NAMESPACE_METADATA {
                    self.namespace = m.metadata.get("namespace").cloned();
                }
                self.mcap.write_metadata(&m).map_err(|e| self.err(e))?;
            }
            _ => {}
        }
        Ok(())
    }
}

/// Copies the whole records of `input` (as `scan` found them), then the open chunk's whole
/// records, into a new MCAP at `output`: what it kept and lost, its profile and the namespace
/// braco recorded.
fn copy_whole(input: &Path, output: &Path, scan: &Scan) -> Result<(Stats, Lost, String, Option<String>), Error> {
    let io = |e| Error::io(input, e);
    let (profile, library) = header(input)?;
    let out = File::create(output).map_err(|e| Error::io(output, e))?;
    let mcap = mcap::WriteOptions::new()
        .compression(None)
        .chunk_size(Some(CHUNK_BYTES))
        .profile(profile.clone())
        .library(library)
        .create(Durable(std::io::BufWriter::new(out)))
        .map_err(|e| Error::Mcap { file: output.to_path_buf(), reason: crate::why(&e) })?;
    let mut copy = Copy {
        mcap,
        file: output.to_path_buf(),
        schemas: BTreeMap::new(),
        channels: BTreeMap::new(),
        added_schemas: BTreeSet::new(),
        kept: Stats::default(),
        lost: Lost::default(),
        namespace: None,
    };
    let modified = std::fs::metadata(input).and_then(|m| m.modified()).ok();
    copy.lost.last_write_ns = modified.and_then(|t| t.duration_since(UNIX_EPOCH).ok()).map(|d| d.as_nanos() as u64);

    // The whole part, through the crate's reader (chunks decompressed, the records inside).
    let whole = File::open(input).map_err(io)?.take(scan.whole_end);
    let mut failed = None;
    let read = read::stream_records(whole, true, |record| match copy.take(record) {
        Ok(()) => Ok(ControlFlow::Continue(())),
        Err(e) => {
            let reason = e.to_string();
            failed = Some(e);
            Err(reason)
        }
    });
    if let Some(e) = failed {
        return Err(e);
    }
    match (read, scan.cut) {
        // A damaged record inside: what follows it is lost, how much is not known.
        (Err(reason), _) => copy.lost.damage = Some(reason),
        (Ok(_), Some((offset, op::CHUNK))) => copy.lost.bytes = scan.len - open_chunk(input, offset, scan.len, &mut copy)?,
        (Ok(_), Some((offset, _))) => copy.lost.bytes = scan.len - offset,
        (Ok(_), None) => {}
    }
    copy.mcap.finish().map_err(|e| copy.err(e))?;
    Ok((copy.kept, copy.lost, profile, copy.namespace))
}

/// Reads the records of the chunk left open at `offset` into `copy`, up to the first one the
/// end of the file cuts: the offset where the whole records end. A compressed open chunk cannot
/// be read this way and is dropped (braco writes its chunks uncompressed).
fn open_chunk(input: &Path, offset: u64, len: u64, copy: &mut Copy) -> Result<u64, Error> {
    let io = |e| Error::io(input, e);
    let mut f = BufReader::new(File::open(input).map_err(io)?);
    // opcode, record length, message start and end time, uncompressed size and crc.
    let fixed = 1 + 8 + 8 + 8 + 8 + 4;
    f.seek(SeekFrom::Start(offset + fixed)).map_err(io)?;
    let mut pos = offset + fixed;
    let Some(compression_len) = read_u32(&mut f, &mut pos, len) else { return Ok(offset) };
    if compression_len != 0 {
        return Ok(offset);
    }
    if read_u64(&mut f, &mut pos, len).is_none() {
        return Ok(offset);
    }
    loop {
        let start = pos;
        let Some(opcode) = read_u8(&mut f, &mut pos, len) else { return Ok(start) };
        let body = read_u64(&mut f, &mut pos, len);
        if body.is_none_or(|b| b > len - pos) {
            copy.lost.cut_message = opcode == op::MESSAGE;
            return Ok(start);
        }
        let body = body.unwrap_or(0);
        let mut data = vec![0u8; body as usize];
        f.read_exact(&mut data).map_err(io)?;
        pos += body;
        let Ok(record) = mcap::parse_record(opcode, &data) else { return Ok(start) };
        copy.take(record)?;
    }
}

fn read_u8(f: &mut impl Read, pos: &mut u64, len: u64) -> Option<u8> {
    let mut b = [0u8; 1];
    (len - *pos >= 1 && f.read_exact(&mut b).is_ok()).then(|| {
        *pos += 1;
        b[0]
    })
}

fn read_u32(f: &mut impl Read, pos: &mut u64, len: u64) -> Option<u32> {
    let mut b = [0u8; 4];
    (len.saturating_sub(*pos) >= 4 && f.read_exact(&mut b).is_ok()).then(|| {
        *pos += 4;
        u32::from_le_bytes(b)
    })
}

fn read_u64(f: &mut impl Read, pos: &mut u64, len: u64) -> Option<u64> {
    let mut b = [0u8; 8];
    (len.saturating_sub(*pos) >= 8 && f.read_exact(&mut b).is_ok()).then(|| {
        *pos += 8;
        u64::from_le_bytes(b)
    })
}

/// The file's profile and library, from its header record.
fn header(file: &Path) -> Result<(String, String), Error> {
    let f = File::open(file).map_err(|e| Error::io(file, e))?;
    let mut found = None;
    // The header is the first record: the reading stops there, and what it says of the rest
    // of the file (damaged, cut) is for the copy to find.
    let _first_record_only = read::stream_records(f, true, |record| {
        Ok(match record {
            Record::Header(h) => {
                found = Some((h.profile, h.library));
                ControlFlow::Break(())
            }
            _ => ControlFlow::Break(()),
        })
    });
    found.ok_or_else(|| Error::Damaged { file: file.to_path_buf(), after: 0, reason: "it has no header record".into() })
}
