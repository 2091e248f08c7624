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

mod convert;
pub mod ros;
mod tf;

use braco_msgs as b;
use braco_msgs::{Format, Message};
use serde::{de::DeserializeOwned, Serialize};

pub use convert::Unrepresentable;
pub use tf::TfTree;

/// The message encoding of CDR channels (rosbag2's `serialization_format`).
pub const CDR: &str = "cdr";
/// The schema encoding of ROS 2 message definitions.
pub const ROS2MSG: &str = "ros2msg";
/// The type of payloads braco cannot type (a script's own keys): their bytes and Zenoh encoding.
pub const UNTYPED: &str = "braco_msgs/msg/Untyped";

/// Every braco type, its ROS 2 type (its standard twin, or braco's own definition), and the
/// Rust struct CDR carries: the one table both directions are generated from.
macro_rules! twins {
    ($m:ident) => {
        $m! {
            // Read back as their own kinds of `Decoded` (see `decode_cdr`).
            [
                JointState => "sensor_msgs/msg/JointState", ros::JointState;
                LinkPoses => "tf2_msgs/msg/TFMessage", ros::TFMessage;
            ]
            Float64 => "std_msgs/msg/Float64", b::Float64;
            Bool => "std_msgs/msg/Bool", b::Bool;
            UInt64 => "std_msgs/msg/UInt64", b::UInt64;
            JointControllerState => "control_msgs/msg/JointControllerState", ros::JointControllerState;
            Clock => "rosgraph_msgs/msg/Clock", ros::Clock;
            PoseStamped => "geometry_msgs/msg/PoseStamped", ros::PoseStamped;
            Pose => "geometry_msgs/msg/Pose", b::Pose;
            Point => "geometry_msgs/msg/Point", b::Point;
            Quaternion => "geometry_msgs/msg/Quaternion", b::Quaternion;
            JointTrajectory => "trajectory_msgs/msg/JointTrajectory", ros::JointTrajectory;
            JointTrajectoryPoint => "trajectory_msgs/msg/JointTrajectoryPoint", ros::JointTrajectoryPoint;
            Log => "rcl_interfaces/msg/Log", ros::Log;
            JointGoal => "braco_msgs/msg/JointGoal", ros::braco::JointGoal;
            PoseGoal => "braco_msgs/msg/PoseGoal", ros::braco::PoseGoal;
            MotionResult => "braco_msgs/msg/MotionResult", ros::braco::MotionResult;
            StepResponse => "braco_msgs/msg/StepResponse", ros::braco::StepResponse;
            JointEfforts => "braco_msgs/msg/JointEfforts", ros::braco::JointCommands;
            JointPositions => "braco_msgs/msg/JointPositions", ros::braco::JointCommands;
            SceneObject => "braco_msgs/msg/SceneObject", ros::braco::SceneObject;
            PlanningScene => "braco_msgs/msg/PlanningScene", ros::braco::PlanningScene;
            PlanGoal => "braco_msgs/msg/PlanGoal", ros::braco::PlanGoal;
            PlanResult => "braco_msgs/msg/PlanResult", ros::braco::PlanResult;
            VelocityGoal => "braco_msgs/msg/VelocityGoal", b::VelocityGoal;
            Jacobian => "braco_msgs/msg/Jacobian", b::Jacobian;
            TrajectoryGoal => "braco_msgs/msg/TrajectoryGoal", ros::braco::TrajectoryGoal;
            CollisionCheck => "braco_msgs/msg/CollisionCheck", ros::braco::CollisionCheck;
            CollisionReport => "braco_msgs/msg/CollisionReport", b::CollisionReport;
        }
    };
}

macro_rules! twin_table {
    ([$($sb:ident => $sr:literal, $sc:ty;)*] $($braco:ident => $ros:literal, $carrier:ty;)*) => {
        /// Each braco type, and its ROS 2 type.
        const TWINS: &[(&str, &str)] = &[$((stringify!($sb), $sr),)* $((stringify!($braco), $ros)),*];
    };
}
twins!(twin_table);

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
    fn write<B: Message, R: Serialize + From<B>>(payload: &[u8], encoding: Option<&str>) -> Result<Vec<u8>, Error> {
        Ok(cdr(&R::from(B::decode(payload, encoding)?)))
    }
    macro_rules! by_type {
        ([$($sb:ident => $sr:literal, $sc:ty;)*] $($braco:ident => $ros:literal, $carrier:ty;)*) => {
            match braco_type {
                $(stringify!($sb) => write::<b::$sb, $sc>(payload, encoding),)*
                $(stringify!($braco) => write::<b::$braco, $carrier>(payload, encoding),)*
                other => Err(b::registry::RegistryError::UnknownType(other.to_string()).into()),
            }
        };
    }
    twins!(by_type)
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
    let err = |reason: String| Error::Cdr { ros_type: name.to_string(), reason };
    fn read<R: DeserializeOwned, B: Message + TryFrom<R>>(data: &[u8]) -> Result<B, String>
    where
        B::Error: std::fmt::Display,
    {
        B::try_from(uncdr::<R>(data).map_err(|e| e.to_string())?).map_err(|e| e.to_string())
    }
    fn message<T: Message>(m: T) -> Decoded {
        Decoded::Message { type_name: T::TYPE, payload: m.encode(Format::Postcard) }
    }
    macro_rules! by_name {
        ([$($sb:ident => $sr:literal, $sc:ty;)*] $($braco:ident => $ros:literal, $carrier:ty;)*) => {
            match name {
                // Kept typed: a replay may turn joint states into goals.
                "sensor_msgs/msg/JointState" => Decoded::JointState(read::<ros::JointState, b::JointState>(data).map_err(err)?),
                // A tree of frames, which a TfTree poses.
                "tf2_msgs/msg/TFMessage" => Decoded::Tf(uncdr::<ros::TFMessage>(data).map_err(|e| err(e.to_string()))?.transforms),
                UNTYPED => {
                    let u: ros::braco::Untyped = uncdr(data).map_err(|e| err(e.to_string()))?;
                    Decoded::Untyped { encoding: u.encoding, payload: u.data }
                }
                $($ros => message(read::<$carrier, b::$braco>(data).map_err(err)?),)*
                other => return Err(Error::Unmapped(other.to_string())),
            }
        };
    }
    Ok(twins!(by_name))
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

/// CDR bytes that are not a value of the type asked for.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    /// Fewer than the 4 bytes of the encapsulation header.
    #[error("{0} bytes, shorter than the CDR header")]
    Short(usize),
    /// Another encapsulation than plain CDR.
    #[error("encapsulation {0:#04x}{1:02x} is not plain CDR (braco reads CDR_LE and CDR_BE)")]
    Encapsulation(u8, u8),
    /// The body does not decode as the type.
    #[error(transparent)]
    Body(#[from] re_cdr::Error),
}

/// A CDR payload (with its encapsulation header) as a value.
pub fn uncdr<T: DeserializeOwned>(data: &[u8]) -> Result<T, CdrError> {
    let (head, body) = data.split_at_checked(4).ok_or(CdrError::Short(data.len()))?;
    let decoded = match (head[0], head[1]) {
        (0x00, 0x01) => re_cdr::from_bytes::<T, re_cdr::LittleEndian>(body),
        (0x00, 0x00) => re_cdr::from_bytes::<T, re_cdr::BigEndian>(body),
        (a, c) => return Err(CdrError::Encapsulation(a, c)),
    };
    Ok(decoded.map(|(v, _)| v)?)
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
        let plan = b::PlanResult {
            id: "p".into(),
            status: b::MotionStatus::Rejected,
            path: vec![vec![0.0, 1.0], vec![2.0, 3.0]],
            trajectory: b::JointTrajectory {
                stamp: 0.0,
                joint_names: vec!["a".into()],
                points: vec![b::JointTrajectoryPoint { positions: vec![0.5], time_from_start: 1.5, ..Default::default() }],
            },
            planning_time: 0.25,
            ..Default::default()
        };
        let Decoded::Message { payload, .. } = round_trip(&plan) else { panic!() };
        assert_eq!(b::PlanResult::decode(&payload, Some(&Format::Postcard.encoding(b::PlanResult::TYPE))).unwrap(), plan);
        let goal = b::PlanGoal { id: "g".into(), target: Some([0.4, 0.2, 0.3]), max_iterations: Some(10), ..Default::default() };
        let Decoded::Message { payload, .. } = round_trip(&goal) else { panic!() };
        assert_eq!(b::PlanGoal::decode(&payload, Some(&Format::Postcard.encoding(b::PlanGoal::TYPE))).unwrap(), goal);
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
