//! rosbag2's `metadata.yaml`: what `ros2 bag record` writes beside its storage files, and
//! what `ros2 bag info` and readers such as `rosbags` read first.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// How many messages a topic got, and as what.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicStats {
    /// The ROS 2 type (`sensor_msgs/msg/JointState`), `braco_msgs/msg/<Type>`, or, in braco's
    /// format, the Zenoh encoding.
    pub type_name: String,
    /// `cdr`, or the Zenoh encoding in braco's format.
    pub serialization_format: String,
    /// Messages written.
    pub count: u64,
}

/// What a recording holds so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// Messages written.
    pub messages: u64,
    /// Bytes of message data written (what the messages take in the file, before its records).
    pub bytes: u64,
    /// By topic (`/arm_model/joint_states`, or the key in braco's format).
    pub topics: BTreeMap<String, TopicStats>,
    /// Keys whose payloads braco could not type, with why (the first time): kept untyped.
    pub untyped: BTreeMap<String, String>,
    /// Log time of the first and the last message, ns since the Unix epoch.
    pub first_ns: Option<u64>,
    /// See `first_ns`.
    pub last_ns: u64,
}

/// The version of the metadata written: rosbag2's 8 (custom data, type hashes, the distro).
const VERSION: u32 = 8;

#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct Metadata {
    pub rosbag2_bagfile_information: BagInfo,
}

#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct BagInfo {
    pub version: u32,
    pub storage_identifier: String,
    #[serde(default)]
    pub relative_file_paths: Vec<String>,
    #[serde(default, skip_deserializing)]
    pub duration: Nanoseconds,
    #[serde(default, skip_deserializing)]
    pub starting_time: SinceEpoch,
    #[serde(default)]
    pub message_count: u64,
    #[serde(default, skip_deserializing)]
    pub topics_with_message_count: Vec<TopicCount>,
    #[serde(default)]
    pub compression_format: String,
    #[serde(default)]
    pub compression_mode: String,
    #[serde(default, skip_deserializing)]
    pub files: Vec<FileInfo>,
    #[serde(default, skip_deserializing)]
    pub custom_data: std::collections::BTreeMap<String, String>,
    #[serde(default, skip_deserializing)]
    pub ros_distro: String,
}

#[derive(Debug, Default, Serialize)]
pub(crate) struct Nanoseconds {
    nanoseconds: u64,
}

#[derive(Debug, Default, Serialize)]
pub(crate) struct SinceEpoch {
    nanoseconds_since_epoch: u64,
}

#[derive(Debug, Serialize)]
pub(crate) struct TopicCount {
    topic_metadata: TopicMetadata,
    message_count: u64,
}

#[derive(Debug, Serialize)]
struct TopicMetadata {
    name: String,
    #[serde(rename = "type")]
    type_name: String,
    serialization_format: String,
    offered_qos_profiles: String,
    type_description_hash: String,
}

#[derive(Debug, Serialize)]
pub(crate) struct FileInfo {
    path: String,
    starting_time: SinceEpoch,
    duration: Nanoseconds,
    message_count: u64,
}

/// The `metadata.yaml` of a folder with one MCAP file.
pub(crate) fn to_yaml(stats: &Stats, file_name: &str, namespace: &str) -> String {
    let start = stats.first_ns.unwrap_or(0);
    let duration = stats.last_ns.saturating_sub(start);
    let info = BagInfo {
        version: VERSION,
        storage_identifier: "mcap".into(),
        relative_file_paths: vec![file_name.to_string()],
        duration: Nanoseconds { nanoseconds: duration },
        starting_time: SinceEpoch { nanoseconds_since_epoch: start },
        message_count: stats.messages,
        topics_with_message_count: stats
            .topics
            .iter()
            .map(|(name, t)| TopicCount {
                topic_metadata: TopicMetadata {
                    name: name.clone(),
                    type_name: t.type_name.clone(),
                    serialization_format: t.serialization_format.clone(),
                    offered_qos_profiles: String::new(),
                    type_description_hash: String::new(),
                },
                message_count: t.count,
            })
            .collect(),
        compression_format: String::new(),
        compression_mode: String::new(),
        files: vec![FileInfo {
            path: file_name.to_string(),
            starting_time: SinceEpoch { nanoseconds_since_epoch: start },
            duration: Nanoseconds { nanoseconds: duration },
            message_count: stats.messages,
        }],
        custom_data: [("braco_namespace".to_string(), namespace.to_string())].into(),
        ros_distro: String::new(),
    };
    // Plain structs of strings and numbers: serializing them cannot fail.
    serde_yaml_ng::to_string(&Metadata { rosbag2_bagfile_information: info }).unwrap_or_default()
}

/// Reads a folder's `metadata.yaml`: the storage and its files.
pub(crate) fn read(text: &str) -> Result<BagInfo, String> {
    serde_yaml_ng::from_str::<Metadata>(text).map(|m| m.rosbag2_bagfile_information).map_err(|e| e.to_string())
}
