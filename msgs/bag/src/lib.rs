//! Bags: what `braco record` writes and `braco replay` reads.
//!
//! - [`Writer`] takes Zenoh samples (key, encoding, payload, arrival time) and writes a
//!   rosbag2 MCAP file ([`Format::Ros2`], the default: ROS 2 types, CDR, `ros2msg` schemas,
//!   ROS-style topic names, and `metadata.yaml` when the output is a folder) or braco's own
//!   MCAP ([`Format::Braco`]: the payloads byte for byte under their Zenoh encodings).
//! - [`open`] reads a rosbag2 folder, MCAP or sqlite3 file, or braco's own MCAP, and
//!   [`Bag::for_each`] hands out its messages in log order; [`braco_ros2::decode`] turns each
//!   into braco's message.
//!
//! - [`recover`] mends a bag whose recorder died before it closed it: the writer closes a
//!   chunk at least every second ([`CHUNK_SECONDS_NS`]), so at most that much is lost.
//!
//! No Zenoh here: the CLI (`braco record`, `braco replay`) subscribes and publishes.
//!
//! MCAP is Foxglove's `mcap` crate; sqlite3 is `rusqlite` with sqlite built in.

mod metadata;
mod read;
mod recover;
mod write;

use std::path::{Path, PathBuf};

pub use metadata::{Stats, TopicStats};
pub use read::{open, Bag, BagMessage, Kind};
pub use recover::{recover, Lost, Recovery};
pub use write::{Writer, BUFFER_BYTES, CHUNK_BYTES, CHUNK_SECONDS_NS};

/// The name of the MCAP metadata record where braco keeps the namespace it recorded.
pub const NAMESPACE_METADATA: &str = "braco";

/// The format of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// rosbag2 MCAP, which ROS 2 tools, Foxglove and `rosbags` read.
    #[default]
    Ros2,
    /// braco's own MCAP: every payload as it was on Zenoh.
    Braco,
}

impl std::str::FromStr for Format {
    type Err = braco_msgs::UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        braco_msgs::parse_name(s, "bag format", "`ros2` (rosbag2 MCAP) or `braco`")
    }
}

/// What went wrong with a bag, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {source}", file.display())]
    Io { file: PathBuf, source: std::io::Error },
    /// The output file exists, or the output folder already holds files.
    #[error("{} exists (a recording is never overwritten): give a new folder or FILE.mcap", .0.display())]
    Exists(PathBuf),
    /// Not MCAP, not sqlite3.
    #[error("{} is neither an MCAP nor an sqlite3 file: braco replays rosbag2 bags (a folder, .mcap or .db3) and its own recordings", .0.display())]
    NotABag(PathBuf),
    /// An MCAP of a profile braco does not read.
    #[error("{} is an MCAP of profile `{profile}`; braco replays `ros2` and `braco` bags (a ROS 1 bag converts with `rosbags-convert`)", file.display())]
    Profile { file: PathBuf, profile: String },
    /// The MCAP writer failed.
    #[error("{}: {reason}", file.display())]
    Mcap { file: PathBuf, reason: String },
    /// The sqlite3 database could not be read.
    #[error("{}: not a readable rosbag2 sqlite3 database: {reason}", file.display())]
    Sqlite { file: PathBuf, reason: String },
    /// A rosbag2 folder's `metadata.yaml` is not one.
    #[error("{}: {reason}", file.display())]
    Metadata { file: PathBuf, reason: String },
    /// The file is damaged or truncated after `after` messages.
    #[error("{} is damaged or truncated after {after} messages: {reason}", file.display())]
    Damaged { file: PathBuf, after: u64, reason: String },
}

/// What an MCAP error says, with the file system's own words for an I/O error ("No space
/// left on device"), which the crate's message leaves out.
pub(crate) fn why(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => io.to_string(),
        other => other.to_string(),
    }
}

impl Error {
    fn io(file: &Path, source: std::io::Error) -> Error {
        Error::Io { file: file.to_path_buf(), source }
    }
}

#[cfg(test)]
mod tests {
    use std::ops::ControlFlow;

    use braco_msgs::{Format as Wire, JointState, Message};

    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("braco-bag-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn read_all(path: &Path) -> Vec<(String, String, String, u64, Vec<u8>)> {
        let bag = open(path).unwrap();
        let mut out = Vec::new();
        bag.for_each(|m| {
            out.push((m.topic.into(), m.type_name.into(), m.encoding.into(), m.log_time, m.data.to_vec()));
            ControlFlow::Continue(())
        })
        .unwrap();
        out
    }

    #[test]
    fn a_folder_gets_a_rosbag2_mcap_and_its_metadata_yaml() {
        let dir = temp("folder");
        let mut w = Writer::create(&dir, Format::Ros2, "arm").unwrap();
        let js = JointState { stamp: 0.5, name: vec!["j".into()], position: vec![1.0], ..Default::default() };
        w.write("arm/joint_states", "application/postcard;JointState", &js.encode(Wire::Postcard), 10).unwrap();
        w.write("arm/fk/goal", "application/json", br#"{"position": [0.1]}"#, 20).unwrap();
        w.write("arm/mine", "zenoh/bytes", &[0xff, 0xfe], 30).unwrap();
        let stats = w.finish().unwrap();
        assert_eq!(stats.messages, 3);
        assert_eq!(stats.topics["/arm/joint_states"].type_name, "sensor_msgs/msg/JointState");
        assert_eq!(stats.topics["/arm/fk/goal"].type_name, "braco_msgs/msg/JointGoal");
        assert!(stats.untyped["arm/mine"].contains("name no type"), "{:?}", stats.untyped);

        let yaml = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
        assert!(yaml.contains("storage_identifier: mcap") && yaml.contains("message_count: 3"), "{yaml}");
        let bag = open(&dir).unwrap();
        assert_eq!((bag.kind, bag.namespace.as_deref()), (Kind::Ros2Mcap, Some("arm")));
        let all = read_all(&dir);
        assert_eq!(all[0].0, "/arm/joint_states");
        let back = braco_ros2::decode(&all[0].1, &all[0].2, &all[0].4).unwrap();
        assert_eq!(back, braco_ros2::Decoded::JointState(js));
        assert_eq!(all[2].1, braco_ros2::UNTYPED);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn braco_s_own_format_keeps_the_payloads_byte_for_byte() {
        let dir = temp("braco");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("run.mcap");
        let mut w = Writer::create(&file, Format::Braco, "arm").unwrap();
        w.write("arm/x", "application/json", b"[1]", 5).unwrap();
        w.finish().unwrap();
        assert_eq!(open(&file).unwrap().kind, Kind::Braco);
        assert_eq!(read_all(&file), [("arm/x".into(), String::new(), "application/json".into(), 5, b"[1]".to_vec())]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_recording_is_never_overwritten() {
        let dir = temp("full");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("keep.txt"), "x").unwrap();
        assert!(matches!(Writer::create(&dir, Format::Ros2, "arm"), Err(Error::Exists(_))));
        let file = dir.join("keep.mcap");
        std::fs::write(&file, "x").unwrap();
        assert!(matches!(Writer::create(&file, Format::Braco, "arm"), Err(Error::Exists(_))));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_truncated_file_gives_the_messages_before_the_cut_then_says_so() {
        let dir = temp("cut");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("run.mcap");
        let mut w = Writer::create(&file, Format::Ros2, "arm").unwrap();
        for i in 0..100u64 {
            w.write("arm/c/command", "application/json", format!("{i}").as_bytes(), i).unwrap();
        }
        w.finish().unwrap();
        let bytes = std::fs::read(&file).unwrap();
        std::fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
        let bag = open(&file).unwrap();
        let mut seen = 0;
        let err = bag
            .for_each(|_| {
                seen += 1;
                ControlFlow::Continue(())
            })
            .unwrap_err();
        assert!(matches!(err, Error::Damaged { after, .. } if after == seen), "{err}");
        assert!(seen > 10, "{seen}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn not_a_bag_and_another_profile_are_named() {
        let dir = temp("bad");
        std::fs::create_dir_all(&dir).unwrap();
        let text = dir.join("notes.mcap");
        std::fs::write(&text, "hello").unwrap();
        assert!(open(&text).unwrap_err().to_string().contains("neither an MCAP nor an sqlite3 file"));
        let ros1 = dir.join("ros1.mcap");
        let mut w =
            mcap::WriteOptions::new().profile("ros1").create(std::io::BufWriter::new(std::fs::File::create(&ros1).unwrap())).unwrap();
        w.finish().unwrap();
        drop(w);
        let e = open(&ros1).unwrap_err().to_string();
        assert!(e.contains("profile `ros1`"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A writer that dies as a killed process does: nothing after its last flush is closed,
    /// and what its buffer held never reaches the file.
    fn die(w: Writer) {
        std::mem::forget(w);
    }

    fn joint_state(i: u64) -> Vec<u8> {
        JointState { stamp: i as f64 * 0.01, name: vec!["j".into()], position: vec![i as f64], ..Default::default() }.encode(Wire::Postcard)
    }

    #[test]
    fn a_killed_recording_loses_at_most_its_last_second_and_recover_mends_it_in_place() {
        let dir = temp("killed");
        let mut w = Writer::create(&dir, Format::Ros2, "arm").unwrap();
        // 3.5 s of joint states at 100 Hz, log times 10 ms apart.
        let n = 350u64;
        for i in 0..n {
            w.write("arm/joint_states", "application/postcard;JointState", &joint_state(i), 1_000_000_000 + i * 10_000_000).unwrap();
        }
        let file = w.file().to_path_buf();
        die(w);
        assert!(!dir.join("metadata.yaml").exists());
        let before = open(&dir).unwrap();
        assert_eq!(before.unfinished(), [file.as_path()]);

        let r = recover(&dir, None).unwrap();
        assert_eq!(r.mended.as_deref(), Some(dir.as_path()));
        let broken = r.broken.clone().unwrap();
        assert!(broken.join(file.file_name().unwrap()).exists(), "the bag as it was is kept");
        // The last close was at 3 s: at most the last second (and a buffer's tail) is gone.
        assert!(r.kept.messages >= n - 100 && r.kept.messages <= n, "{r:?}");
        assert_eq!(r.kept.topics["/arm/joint_states"].count, r.kept.messages);
        assert_eq!(r.lost.messages, 0);
        assert!(r.lost.damage.is_none(), "{r:?}");

        let after = open(&dir).unwrap();
        assert!(after.unfinished().is_empty());
        let all = read_all(&dir);
        assert_eq!(all.len() as u64, r.kept.messages);
        for (i, m) in all.iter().enumerate() {
            assert_eq!(m.3, 1_000_000_000 + i as u64 * 10_000_000, "message {i} in order, none skipped");
        }
        let yaml = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
        assert!(yaml.contains(&format!("message_count: {}", r.kept.messages)), "{yaml}");
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&broken);
    }

    #[test]
    fn a_recording_cut_mid_record_keeps_the_open_chunk_s_whole_records() {
        let dir = temp("cut-open");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("run.mcap");
        let mut w = Writer::create(&file, Format::Braco, "arm").unwrap();
        for i in 0..50u64 {
            w.write("arm/x", "application/json", format!("[{i}]").as_bytes(), i).unwrap();
        }
        w.flush().unwrap();
        for i in 50..60u64 {
            w.write("arm/x", "application/json", format!("[{i}]").as_bytes(), i).unwrap();
        }
        w.finish().unwrap();
        // Make the second chunk the one left open: cut inside its last record (3 bytes short)
        // and put back the writer's placeholder length, as a recorder killed mid-chunk leaves it.
        let mut bytes = std::fs::read(&file).unwrap();
        let (mut pos, mut chunks) = (8usize, Vec::new());
        while pos + 9 <= bytes.len() && bytes[pos] != mcap::records::op::DATA_END {
            let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap()) as usize;
            if bytes[pos] == mcap::records::op::CHUNK {
                chunks.push((pos, pos + 9 + len));
            }
            pos += 9 + len;
        }
        let (open_at, open_end) = chunks[1];
        bytes.truncate(open_end - 3);
        bytes[open_at + 1..open_at + 9].copy_from_slice(&u64::MAX.to_le_bytes());
        std::fs::write(&file, &bytes).unwrap();

        let out = dir.join("mended.mcap");
        let r = recover(&file, Some(&out)).unwrap();
        assert_eq!(r.kept.messages, 59, "the whole records of the open chunk are kept, the cut one lost: {r:?}");
        let last_record = 1 + 8 + 2 + 4 + 8 + 8 + b"[59]".len();
        assert_eq!(r.lost.bytes as usize, last_record - 3);
        assert!(r.lost.cut_message, "the record cut short is a message");
        assert_eq!(read_all(&out).last().map(|m| m.4.clone()), Some(b"[58]".to_vec()));
        assert!(matches!(recover(&file, Some(&out)), Err(Error::Exists(_))), "never overwritten");
        let again = recover(&out, None).unwrap();
        assert_eq!(again.mended, None, "a whole bag is left as it is");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
