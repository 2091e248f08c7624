//! braco's messages as a ROS 2 bag holds them, and back.
//!
//! Each braco type with a standard ROS 2 twin is written as that twin, CDR-encoded (the
//! `cdr` message encoding of rosbag2) with its `ros2msg` definition as the schema; the types
//! with no twin get a definition of braco's own (`braco_msgs/msg/<Type>`, in [`ros::braco`]),
//! CDR as well. Reading goes the other way, for braco's own bags and for bags a ROS 2 system
//! recorded.
//!
//! Why CDR for braco's own types too, and not JSON with a JSON Schema: `rosbags` refuses to
//! open a bag that has a single channel in another serialization than CDR, and `ros2 bag play`
//! plays CDR only; with a definition in the bag, readers that take the definitions from the
//! bag (rosbags' `AnyReader` and Foxglove's `mcap-ros2-support`, both in the tests; Foxglove
//! itself) decode these channels by their fields.
//!
//! | braco | ROS 2 | what does not carry over |
//! |---|---|---|
//! | `JointState` | `sensor_msgs/msg/JointState` | |
//! | `Float64`, `Bool`, `UInt64` | `std_msgs/msg/Float64`, `Bool`, `UInt64` | |
//! | `JointControllerState` | `control_msgs/msg/JointControllerState` | `joint` (the topic names the controller) |
//! | `Clock` | `rosgraph_msgs/msg/Clock` | `step` |
//! | `LinkPoses` (`tf`) | `tf2_msgs/msg/TFMessage`, every link a child of `world` | |
//! | `PoseStamped`, `Pose`, `Point`, `Quaternion` | `geometry_msgs/msg/…` | `PoseStamped.child_frame_id` |
//! | `JointTrajectory`, `JointTrajectoryPoint` | `trajectory_msgs/msg/…` | |
//! | `Log` (`rosout`) | `rcl_interfaces/msg/Log` | the key goes in `file` |
//! | the others (`MotionResult`, `JointGoal`, `PoseGoal`, `StepResponse`, `JointEfforts`, `JointPositions`) | `braco_msgs/msg/<Type>` | |
//!
//! Every header stamp is simulated time, as braco's `stamp` fields are.
//!
//! CDR is [`re_cdr`]'s (rerun's, already in braco's build under the logger): serde for
//! static types, plain CDR with 8-byte alignment as ROS 2 writes it. This crate adds only the
//! 4-byte encapsulation header and the message definitions (in [`ros`]), which no maintained
//! crate ships without a ROS installation.

pub mod ros;
mod tf;

use braco_msgs as b;
use braco_msgs::{Format, Message};
use serde::{de::DeserializeOwned, Serialize};

pub use tf::TfTree;

/// The message encoding of CDR channels (rosbag2's `serialization_format`).
pub const CDR: &str = "cdr";
/// The schema encoding of ROS 2 message definitions.
pub const ROS2MSG: &str = "ros2msg";
/// The type of payloads braco cannot type (a script's own keys): their bytes and Zenoh encoding.
pub const UNTYPED: &str = "braco_msgs/msg/Untyped";

/// Each braco type, and its ROS 2 type: its standard twin, or braco's own definition.
const TWINS: &[(&str, &str)] = &[
    ("JointState", "sensor_msgs/msg/JointState"),
    ("Float64", "std_msgs/msg/Float64"),
    ("Bool", "std_msgs/msg/Bool"),
    ("UInt64", "std_msgs/msg/UInt64"),
    ("JointControllerState", "control_msgs/msg/JointControllerState"),
    ("Clock", "rosgraph_msgs/msg/Clock"),
    ("LinkPoses", "tf2_msgs/msg/TFMessage"),
    ("PoseStamped", "geometry_msgs/msg/PoseStamped"),
    ("Pose", "geometry_msgs/msg/Pose"),
    ("Point", "geometry_msgs/msg/Point"),
    ("Quaternion", "geometry_msgs/msg/Quaternion"),
    ("JointTrajectory", "trajectory_msgs/msg/JointTrajectory"),
    ("JointTrajectoryPoint", "trajectory_msgs/msg/JointTrajectoryPoint"),
    ("Log", "rcl_interfaces/msg/Log"),
    ("JointGoal", "braco_msgs/msg/JointGoal"),
    ("PoseGoal", "braco_msgs/msg/PoseGoal"),
    ("MotionResult", "braco_msgs/msg/MotionResult"),
    ("StepResponse", "braco_msgs/msg/StepResponse"),
    ("JointEfforts", "braco_msgs/msg/JointEfforts"),
    ("JointPositions", "braco_msgs/msg/JointPositions"),
];

/// The frame every link of a `LinkPoses` is posed in, as a TF parent.
pub const WORLD_FRAME: &str = "world";

/// What went wrong between a braco message and its ROS 2 form.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The bag's type has no braco counterpart.
    #[error("braco does not map {0}")]
    Unmapped(String),
    /// The CDR bytes did not decode as the type.
    #[error("a {ros_type} that does not decode as CDR: {reason}")]
    Cdr { ros_type: String, reason: String },
    /// The braco payload did not decode.
    #[error(transparent)]
    Braco(#[from] b::DecodeError),
    /// The braco type is unknown.
    #[error(transparent)]
    Registry(#[from] b::registry::RegistryError),
}

/// A channel's schema in a bag.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    /// `sensor_msgs/msg/JointState`, `braco_msgs/msg/MotionResult`.
    pub name: String,
    /// [`ROS2MSG`].
    pub encoding: &'static str,
    /// The definition.
    pub data: String,
    /// How the channel's messages are encoded: [`CDR`].
    pub message_encoding: &'static str,
}

/// The ROS 2 type of a braco type (every braco type has one).
pub fn twin_of(braco_type: &str) -> Option<&'static str> {
    TWINS.iter().find(|(b, _)| *b == braco_type).map(|(_, r)| *r)
}

/// The schema a channel of `braco_type` gets: the definition of its ROS 2 type.
pub fn schema(braco_type: &str) -> Result<Schema, Error> {
    let twin = twin_of(braco_type).ok_or_else(|| b::registry::RegistryError::UnknownType(braco_type.to_string()))?;
    ros_schema(twin)
}

fn ros_schema(ros_type: &str) -> Result<Schema, Error> {
    let data = ros::definition(ros_type).ok_or_else(|| Error::Unmapped(ros_type.to_string()))?;
    Ok(Schema { name: ros_type.to_string(), encoding: ROS2MSG, data, message_encoding: CDR })
}

/// The schema of [`UNTYPED`] channels.
pub fn untyped_schema() -> Schema {
    // Defined in `ros` (a test checks it), as all of braco's own.
    Schema { name: UNTYPED.into(), encoding: ROS2MSG, data: ros::definition(UNTYPED).unwrap_or_default(), message_encoding: CDR }
}

/// A braco payload (`payload` with its Zenoh `encoding`) in the form [`schema`] gives its type.
pub fn encode(braco_type: &str, payload: &[u8], encoding: Option<&str>) -> Result<Vec<u8>, Error> {
    fn de<T: Message>(payload: &[u8], encoding: Option<&str>) -> Result<T, Error> {
        Ok(T::decode(payload, encoding)?)
    }
    macro_rules! d {
        ($t:ident) => {
            de::<b::$t>(payload, encoding)?
        };
    }
    Ok(match braco_type {
        "JointState" => cdr(&joint_state_to_ros(&d!(JointState))),
        "Float64" => cdr(&d!(Float64)),
        "Bool" => cdr(&d!(Bool)),
        "UInt64" => cdr(&d!(UInt64)),
        "JointControllerState" => {
            let s = d!(JointControllerState);
            cdr(&ros::JointControllerState {
                header: header(s.stamp, ""),
                set_point: s.set_point,
                process_value: s.process_value,
                process_value_dot: s.process_value_dot,
                error: s.error,
                time_step: s.time_step,
                command: s.command,
                p: s.p,
                i: s.i,
                d: s.d,
                i_clamp: s.i_clamp,
                antiwindup: s.antiwindup,
            })
        }
        "Clock" => cdr(&ros::Clock { clock: ros::Time::from_secs(d!(Clock).clock) }),
        "LinkPoses" => {
            let poses = d!(LinkPoses);
            let transforms = (poses.name.iter().zip(&poses.pose))
                .map(|(name, pose)| ros::TransformStamped {
                    header: header(poses.stamp, WORLD_FRAME),
                    child_frame_id: name.clone(),
                    transform: ros::Transform { translation: pose.position, rotation: pose.orientation },
                })
                .collect();
            cdr(&ros::TFMessage { transforms })
        }
        "PoseStamped" => {
            let p = d!(PoseStamped);
            cdr(&ros::PoseStamped { header: header(p.stamp, &p.frame_id), pose: p.pose })
        }
        "Pose" => cdr(&d!(Pose)),
        "Point" => cdr(&d!(Point)),
        "Quaternion" => cdr(&d!(Quaternion)),
        "JointTrajectory" => {
            let t = d!(JointTrajectory);
            cdr(&ros::JointTrajectory {
                header: header(t.stamp, ""),
                joint_names: t.joint_names,
                points: t.points.into_iter().map(point_of_trajectory_to_ros).collect(),
            })
        }
        "JointTrajectoryPoint" => cdr(&point_of_trajectory_to_ros(d!(JointTrajectoryPoint))),
        "Log" => {
            let l = d!(Log);
            let level = match l.level {
                b::LogLevel::Debug => 10,
                b::LogLevel::Info => 20,
                b::LogLevel::Warn => 30,
                b::LogLevel::Error => 40,
            };
            cdr(&ros::Log {
                stamp: ros::Time::from_secs(l.stamp),
                level,
                name: l.node,
                msg: l.msg,
                file: l.key,
                function: String::new(),
                line: 0,
            })
        }
        "JointGoal" => {
            let g = d!(JointGoal);
            cdr(&ros::braco::JointGoal { id: g.id, name: g.name, position: g.position, duration: g.duration })
        }
        "PoseGoal" => {
            let g = d!(PoseGoal);
            cdr(&ros::braco::PoseGoal {
                id: g.id,
                position: g.position,
                orientation: g.orientation.map(Vec::from).unwrap_or_default(),
                tip: g.tip,
                branch: g.branch,
                cartesian: g.cartesian,
                duration: g.duration,
            })
        }
        "MotionResult" => {
            let r = d!(MotionResult);
            cdr(&ros::braco::MotionResult {
                stamp: ros::Time::from_secs(r.stamp),
                id: r.id,
                status: b::registry::serde_name(r.status),
                message: r.message,
                name: r.name,
                commanded: r.commanded,
                measured: r.measured,
                predicted: r.predicted,
                reached: r.reached,
                position_error: r.position_error,
                time_to_settle: r.time_to_settle,
                solutions: r.solutions.into_iter().map(|position| ros::braco::JointPositionList { position }).collect(),
            })
        }
        "StepResponse" => {
            let r = d!(StepResponse);
            cdr(&ros::braco::StepResponse {
                stamp: ros::Time::from_secs(r.stamp),
                controller: r.controller,
                joint: r.joint,
                from: r.from,
                to: r.to,
                rise_time: r.rise_time,
                overshoot: r.overshoot,
                settling_time: r.settling_time,
                band: r.band,
                steady_state_error: r.steady_state_error,
                settled: r.settled,
            })
        }
        "JointEfforts" => {
            let e = d!(JointEfforts);
            cdr(&ros::braco::JointCommands { stamp: ros::Time::from_secs(e.stamp), step: e.step, name: e.name, values: e.effort })
        }
        "JointPositions" => {
            let p = d!(JointPositions);
            cdr(&ros::braco::JointCommands { stamp: ros::Time::from_secs(p.stamp), step: p.step, name: p.name, values: p.position })
        }
        other => return Err(b::registry::RegistryError::UnknownType(other.to_string()).into()),
    })
}

/// A payload braco could not type, as the [`UNTYPED`] type holds it.
pub fn encode_untyped(payload: &[u8], encoding: &str) -> Vec<u8> {
    cdr(&ros::braco::Untyped { encoding: encoding.to_string(), data: payload.to_vec() })
}

/// A message read from a bag, as braco carries it.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// Joint states, kept typed: a replay may turn them into goals.
    JointState(b::JointState),
    /// TF: the tree's transforms, for a [`TfTree`] to pose every link.
    Tf(Vec<ros::TransformStamped>),
    /// Any other braco message, postcard-encoded.
    Message { type_name: &'static str, payload: Vec<u8> },
    /// A payload braco could not type when it recorded it: put back as it was.
    Untyped { encoding: String, payload: Vec<u8> },
}

impl Decoded {
    /// The braco type name and the Zenoh payload and encoding to publish. `Tf` needs a
    /// [`TfTree`] first, and gives `None`.
    pub fn into_zenoh(self) -> Option<(String, Vec<u8>)> {
        match self {
            Decoded::JointState(js) => Some((Format::Postcard.encoding(b::JointState::TYPE), js.encode(Format::Postcard))),
            Decoded::Tf(_) => None,
            Decoded::Message { type_name, payload } => Some((Format::Postcard.encoding(type_name), payload)),
            Decoded::Untyped { encoding, payload } => Some((encoding, payload)),
        }
    }
}

/// A bag's message of type `schema_name` (`sensor_msgs/msg/JointState`, or the ROS 1-style
/// `sensor_msgs/JointState`) in `message_encoding` ([`CDR`]) as braco's.
pub fn decode(schema_name: &str, message_encoding: &str, data: &[u8]) -> Result<Decoded, Error> {
    let name = full_name(schema_name);
    match message_encoding {
        CDR => decode_cdr(&name, data),
        other => Err(Error::Unmapped(format!("{name} in the `{other}` encoding (braco reads cdr)"))),
    }
}

/// Whether braco maps a bag type (its messages may still fail to decode).
pub fn is_mapped(schema_name: &str, message_encoding: &str) -> bool {
    let name = full_name(schema_name);
    message_encoding == CDR && (name == UNTYPED || TWINS.iter().any(|(_, r)| *r == name))
}

/// `pkg/Name` → `pkg/msg/Name`; a full name stays.
fn full_name(name: &str) -> String {
    match name.split('/').collect::<Vec<_>>().as_slice() {
        [pkg, msg] => format!("{pkg}/msg/{msg}"),
        _ => name.to_string(),
    }
}

fn decode_cdr(name: &str, data: &[u8]) -> Result<Decoded, Error> {
    fn message<T: Message>(m: T) -> Decoded {
        Decoded::Message { type_name: T::TYPE, payload: m.encode(Format::Postcard) }
    }
    let err = |reason: String| Error::Cdr { ros_type: name.to_string(), reason };
    Ok(match name {
        "sensor_msgs/msg/JointState" => {
            let j: ros::JointState = uncdr(data).map_err(err)?;
            Decoded::JointState(b::JointState {
                stamp: j.header.stamp.as_secs(),
                name: j.name,
                position: j.position,
                velocity: j.velocity,
                effort: j.effort,
            })
        }
        "std_msgs/msg/Float64" => message(uncdr::<b::Float64>(data).map_err(err)?),
        "std_msgs/msg/Bool" => message(uncdr::<b::Bool>(data).map_err(err)?),
        "std_msgs/msg/UInt64" => message(uncdr::<b::UInt64>(data).map_err(err)?),
        "control_msgs/msg/JointControllerState" => {
            let s: ros::JointControllerState = uncdr(data).map_err(err)?;
            message(b::JointControllerState {
                stamp: s.header.stamp.as_secs(),
                joint: String::new(),
                set_point: s.set_point,
                process_value: s.process_value,
                process_value_dot: s.process_value_dot,
                error: s.error,
                time_step: s.time_step,
                command: s.command,
                p: s.p,
                i: s.i,
                d: s.d,
                i_clamp: s.i_clamp,
                antiwindup: s.antiwindup,
            })
        }
        "rosgraph_msgs/msg/Clock" => message(b::Clock { clock: uncdr::<ros::Clock>(data).map_err(err)?.clock.as_secs(), step: 0 }),
        "tf2_msgs/msg/TFMessage" => Decoded::Tf(uncdr::<ros::TFMessage>(data).map_err(err)?.transforms),
        "geometry_msgs/msg/PoseStamped" => {
            let p: ros::PoseStamped = uncdr(data).map_err(err)?;
            message(b::PoseStamped {
                stamp: p.header.stamp.as_secs(),
                frame_id: p.header.frame_id,
                child_frame_id: String::new(),
                pose: p.pose,
            })
        }
        "geometry_msgs/msg/Pose" => message(uncdr::<b::Pose>(data).map_err(err)?),
        "geometry_msgs/msg/Point" => message(uncdr::<b::Point>(data).map_err(err)?),
        "geometry_msgs/msg/Quaternion" => message(uncdr::<b::Quaternion>(data).map_err(err)?),
        "trajectory_msgs/msg/JointTrajectory" => {
            let t: ros::JointTrajectory = uncdr(data).map_err(err)?;
            message(b::JointTrajectory {
                stamp: t.header.stamp.as_secs(),
                joint_names: t.joint_names,
                points: t.points.into_iter().map(point_of_trajectory_from_ros).collect(),
            })
        }
        "trajectory_msgs/msg/JointTrajectoryPoint" => message(point_of_trajectory_from_ros(uncdr(data).map_err(err)?)),
        "rcl_interfaces/msg/Log" => {
            let l: ros::Log = uncdr(data).map_err(err)?;
            let level = match l.level {
                0..=10 => b::LogLevel::Debug,
                11..=20 => b::LogLevel::Info,
                21..=30 => b::LogLevel::Warn,
                _ => b::LogLevel::Error,
            };
            message(b::Log { stamp: l.stamp.as_secs(), level, node: l.name, key: l.file, msg: l.msg })
        }
        "braco_msgs/msg/JointGoal" => {
            let g: ros::braco::JointGoal = uncdr(data).map_err(err)?;
            message(b::JointGoal { id: g.id, name: g.name, position: g.position, duration: g.duration })
        }
        "braco_msgs/msg/PoseGoal" => {
            let g: ros::braco::PoseGoal = uncdr(data).map_err(err)?;
            let orientation = match g.orientation.as_slice() {
                [] => None,
                &[x, y, z, w] => Some([x, y, z, w]),
                other => return Err(err(format!("an orientation of {} numbers (0 or 4)", other.len()))),
            };
            message(b::PoseGoal {
                id: g.id,
                position: g.position,
                orientation,
                tip: g.tip,
                branch: g.branch,
                cartesian: g.cartesian,
                duration: g.duration,
            })
        }
        "braco_msgs/msg/MotionResult" => {
            let r: ros::braco::MotionResult = uncdr(data).map_err(err)?;
            let status = serde_json::from_value(serde_json::Value::String(r.status.clone()))
                .map_err(|_| err(format!("status `{}` is not one of braco's", r.status)))?;
            message(b::MotionResult {
                stamp: r.stamp.as_secs(),
                id: r.id,
                status,
                message: r.message,
                name: r.name,
                commanded: r.commanded,
                measured: r.measured,
                predicted: r.predicted,
                reached: r.reached,
                position_error: r.position_error,
                time_to_settle: r.time_to_settle,
                solutions: r.solutions.into_iter().map(|s| s.position).collect(),
            })
        }
        "braco_msgs/msg/StepResponse" => {
            let r: ros::braco::StepResponse = uncdr(data).map_err(err)?;
            message(b::StepResponse {
                stamp: r.stamp.as_secs(),
                controller: r.controller,
                joint: r.joint,
                from: r.from,
                to: r.to,
                rise_time: r.rise_time,
                overshoot: r.overshoot,
                settling_time: r.settling_time,
                band: r.band,
                steady_state_error: r.steady_state_error,
                settled: r.settled,
            })
        }
        "braco_msgs/msg/JointEfforts" => {
            let c: ros::braco::JointCommands = uncdr(data).map_err(err)?;
            message(b::JointEfforts { stamp: c.stamp.as_secs(), step: c.step, name: c.name, effort: c.values })
        }
        "braco_msgs/msg/JointPositions" => {
            let c: ros::braco::JointCommands = uncdr(data).map_err(err)?;
            message(b::JointPositions { stamp: c.stamp.as_secs(), step: c.step, name: c.name, position: c.values })
        }
        UNTYPED => {
            let u: ros::braco::Untyped = uncdr(data).map_err(err)?;
            Decoded::Untyped { encoding: u.encoding, payload: u.data }
        }
        other => return Err(Error::Unmapped(other.to_string())),
    })
}

/// The CDR encapsulation header of little-endian plain CDR, which ROS 2 writes.
const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// A value as CDR: the encapsulation header, then the little-endian body.
pub fn cdr<T: Serialize>(value: &T) -> Vec<u8> {
    let mut out = CDR_LE.to_vec();
    // Serializing these plain structs cannot fail: they have no maps and no unsized sequences.
    out.extend(re_cdr::to_vec::<T, re_cdr::LittleEndian>(value).unwrap_or_default());
    out
}

/// A CDR payload (with its encapsulation header) as a value.
pub fn uncdr<T: DeserializeOwned>(data: &[u8]) -> Result<T, String> {
    let (head, body) = data.split_at_checked(4).ok_or_else(|| format!("{} bytes, shorter than the CDR header", data.len()))?;
    let decoded = match (head[0], head[1]) {
        (0x00, 0x01) => re_cdr::from_bytes::<T, re_cdr::LittleEndian>(body),
        (0x00, 0x00) => re_cdr::from_bytes::<T, re_cdr::BigEndian>(body),
        (a, c) => return Err(format!("encapsulation {a:#04x}{c:02x} is not plain CDR (braco reads CDR_LE and CDR_BE)")),
    };
    decoded.map(|(v, _)| v).map_err(|e| e.to_string())
}

fn header(stamp: f64, frame_id: &str) -> ros::Header {
    ros::Header { stamp: ros::Time::from_secs(stamp), frame_id: frame_id.to_string() }
}

fn joint_state_to_ros(j: &b::JointState) -> ros::JointState {
    ros::JointState {
        header: header(j.stamp, ""),
        name: j.name.clone(),
        position: j.position.clone(),
        velocity: j.velocity.clone(),
        effort: j.effort.clone(),
    }
}

fn point_of_trajectory_to_ros(p: b::JointTrajectoryPoint) -> ros::JointTrajectoryPoint {
    ros::JointTrajectoryPoint {
        positions: p.positions,
        velocities: p.velocities,
        accelerations: p.accelerations,
        effort: p.effort,
        time_from_start: ros::Time::from_secs(p.time_from_start),
    }
}

fn point_of_trajectory_from_ros(p: ros::JointTrajectoryPoint) -> b::JointTrajectoryPoint {
    b::JointTrajectoryPoint {
        positions: p.positions,
        velocities: p.velocities,
        accelerations: p.accelerations,
        effort: p.effort,
        time_from_start: p.time_from_start.as_secs(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<T: Message + PartialEq + std::fmt::Debug>(m: &T) -> Decoded {
        let s = schema(T::TYPE).unwrap();
        let bytes = encode(T::TYPE, &m.encode(Format::Postcard), Some(&Format::Postcard.encoding(T::TYPE))).unwrap();
        decode(&s.name, s.message_encoding, &bytes).unwrap()
    }

    #[test]
    fn joint_states_are_sensor_msgs_joint_state_in_little_endian_cdr() {
        let js = b::JointState { stamp: 1.5, name: vec!["a".into()], position: vec![0.25], velocity: vec![], effort: vec![] };
        let bytes = encode("JointState", &js.encode(Format::Json), Some(b::JSON_ENCODING)).unwrap();
        // Header (1 s, 500000000 ns, frame_id ""), name ["a"], position [0.25], two empty sequences;
        // the f64 aligned to 8 from the body's start.
        let mut expected = vec![0, 1, 0, 0, 1, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d, 1, 0, 0, 0, 0, 0, 0, 0];
        expected.extend([1, 0, 0, 0, 2, 0, 0, 0, b'a', 0, 0, 0, 1, 0, 0, 0]);
        expected.extend(0.25f64.to_le_bytes());
        expected.extend([0, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(bytes, expected);
        assert_eq!(round_trip(&js), Decoded::JointState(js));
    }

    #[test]
    fn every_type_with_a_twin_comes_back_as_it_went_less_what_the_twin_has_no_field_for() {
        let traj = b::JointTrajectory {
            stamp: 2.0,
            joint_names: vec!["j1".into(), "j2".into()],
            points: vec![b::JointTrajectoryPoint { positions: vec![0.1, 0.2], time_from_start: 1.5, ..Default::default() }],
        };
        let Decoded::Message { type_name, payload } = round_trip(&traj) else { panic!() };
        assert_eq!(type_name, "JointTrajectory");
        assert_eq!(b::JointTrajectory::decode(&payload, Some(&Format::Postcard.encoding(b::JointTrajectory::TYPE))).unwrap(), traj);

        let log = b::Log { stamp: 3.0, level: b::LogLevel::Warn, node: "sim".into(), key: "arm/x".into(), msg: "hm".into() };
        let Decoded::Message { payload, .. } = round_trip(&log) else { panic!() };
        assert_eq!(b::Log::decode(&payload, Some(&Format::Postcard.encoding(b::Log::TYPE))).unwrap(), log);

        let clock = b::Clock { clock: 4.25, step: 4250 };
        let Decoded::Message { payload, .. } = round_trip(&clock) else { panic!() };
        assert_eq!(
            b::Clock::decode(&payload, Some(&Format::Postcard.encoding(b::Clock::TYPE))).unwrap(),
            b::Clock { clock: 4.25, step: 0 }
        );

        let poses = b::LinkPoses {
            stamp: 1.0,
            name: vec!["base".into(), "tip".into()],
            pose: vec![b::Pose::default(), b::Pose { position: b::Point { x: 1.0, y: 2.0, z: 3.0 }, ..Default::default() }],
        };
        let Decoded::Tf(transforms) = round_trip(&poses) else { panic!() };
        assert_eq!(transforms.len(), 2);
        assert!(transforms.iter().all(|t| t.header.frame_id == WORLD_FRAME));
        assert_eq!(transforms[1].transform.translation, ros::Vector3 { x: 1.0, y: 2.0, z: 3.0 });
    }

    #[test]
    fn types_without_a_twin_get_braco_s_own_definition_and_come_back_whole() {
        let s = schema("MotionResult").unwrap();
        assert_eq!((s.name.as_str(), s.encoding, s.message_encoding), ("braco_msgs/msg/MotionResult", ROS2MSG, CDR));
        assert!(s.data.contains("JointPositionList[] solutions") && s.data.contains("MSG: braco_msgs/JointPositionList"), "{}", s.data);
        let r = b::MotionResult {
            id: "g1".into(),
            status: b::MotionStatus::TimedOut,
            solutions: vec![vec![0.1, 0.2], vec![0.3, 0.4]],
            stamp: 2.5,
            ..Default::default()
        };
        let Decoded::Message { payload, .. } = round_trip(&r) else { panic!() };
        assert_eq!(b::MotionResult::decode(&payload, Some(&Format::Postcard.encoding(b::MotionResult::TYPE))).unwrap(), r);
        let g = b::PoseGoal {
            id: "p".into(),
            position: [1.0, 2.0, 3.0],
            orientation: Some([0.0, 0.0, 0.0, 1.0]),
            tip: Some("tool".into()),
            branch: None,
            cartesian: true,
            duration: Some(2.0),
        };
        let Decoded::Message { payload, .. } = round_trip(&g) else { panic!() };
        assert_eq!(b::PoseGoal::decode(&payload, Some(&Format::Postcard.encoding(b::PoseGoal::TYPE))).unwrap(), g);
        let every: Vec<_> = b::MESSAGE_TYPES.iter().filter(|t| schema(t).is_err()).collect();
        assert!(every.is_empty(), "no ROS 2 type for {every:?}");
    }

    #[test]
    fn untyped_payloads_come_back_byte_for_byte() {
        let bin = [0xff, 0x00, 0x12];
        let stored = encode_untyped(&bin, "zenoh/bytes");
        assert_eq!(decode(UNTYPED, CDR, &stored).unwrap(), Decoded::Untyped { encoding: "zenoh/bytes".into(), payload: bin.to_vec() });
        assert!(untyped_schema().data.contains("uint8[] data"));
    }

    #[test]
    fn a_payload_that_is_not_cdr_says_which_type_and_why() {
        let e = decode("sensor_msgs/msg/JointState", CDR, &[0, 1, 0, 0, 9]).unwrap_err();
        assert!(matches!(&e, Error::Cdr { ros_type, .. } if ros_type == "sensor_msgs/msg/JointState"), "{e}");
        let e = decode("std_msgs/Float64", CDR, &[0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]).unwrap_err();
        assert!(e.to_string().contains("not plain CDR"), "{e}");
        assert!(decode("std_msgs/Float64", CDR, &[0, 1]).unwrap_err().to_string().contains("shorter than the CDR header"));
        assert_eq!(decode("sensor_msgs/msg/Imu", CDR, &[]).unwrap_err(), Error::Unmapped("sensor_msgs/msg/Imu".into()));
    }

    #[test]
    fn big_endian_cdr_is_read_too() {
        let mut be = vec![0x00, 0x00, 0x00, 0x00];
        be.extend(0.5f64.to_be_bytes());
        let Decoded::Message { payload, .. } = decode("std_msgs/msg/Float64", CDR, &be).unwrap() else { panic!() };
        assert_eq!(b::Float64::decode(&payload, Some(&Format::Postcard.encoding(b::Float64::TYPE))).unwrap().data, 0.5);
    }
}
