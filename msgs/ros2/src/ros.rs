//! The ROS 2 messages braco's types map to, field for field in CDR order, and their
//! definitions in the `.msg` language (what a bag's `ros2msg` schema holds).
//!
//! The structs are plain serde types: their field order is the CDR layout, so it follows the
//! ROS 2 interface (`sensor_msgs/msg/JointState` is `header, name, position, velocity,
//! effort`), never braco's order. The definitions are written here from the ROS 2 interfaces
//! (Jazzy), fields only: no comments, no constants but `rcl_interfaces/msg/Log`'s levels;
//! [`braco`] holds braco's own, for the types with no ROS twin.

use serde::{Deserialize, Serialize};

/// `std_msgs/msg/Float64`, `Bool` and `UInt64`, and `geometry_msgs/msg/Point`,
/// `Quaternion` and `Pose`: braco's own types, whose fields and order are ROS's.
pub use braco_msgs::{Bool, Float64, Point, Pose, Quaternion, UInt64};

/// `geometry_msgs/msg/Vector3`: the layout of a point.
pub type Vector3 = Point;

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the clock's epoch (for braco,
/// the start of the simulation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Time {
    /// s.
    pub sec: i32,
    /// ns, below 1 000 000 000.
    pub nanosec: u32,
}

impl Time {
    /// A time in seconds (f64) as ROS writes it: whole seconds and the nanoseconds after
    /// them. Not-a-number and negative times become 0; beyond `i32::MAX` s, the largest time.
    pub fn from_secs(t: f64) -> Time {
        if t.is_nan() || t <= 0.0 {
            return Time::default();
        }
        if t >= i32::MAX as f64 {
            return Time { sec: i32::MAX, nanosec: 999_999_999 };
        }
        let sec = t.floor();
        let nanosec = ((t - sec) * 1e9).round().min(999_999_999.0) as u32;
        Time { sec: sec as i32, nanosec }
    }

    /// The time in seconds (the nanoseconds divided, not multiplied, so that 0.03 s comes
    /// back as 0.03).
    pub fn as_secs(self) -> f64 {
        self.sec as f64 + self.nanosec as f64 / 1e9
    }
}

/// `builtin_interfaces/msg/Duration`, the same layout as [`Time`].
pub type Duration = Time;

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Simulated time of the data.
    pub stamp: Time,
    /// The frame the data is in (empty for joint states).
    pub frame_id: String,
}

/// `sensor_msgs/msg/JointState`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// `control_msgs/msg/JointControllerState`, as in ROS 1 and control_msgs 4 (Humble): the
/// controlled joint is the topic's, not a field.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointControllerState {
    pub header: Header,
    pub set_point: f64,
    pub process_value: f64,
    pub process_value_dot: f64,
    pub error: f64,
    pub time_step: f64,
    pub command: f64,
    pub p: f64,
    pub i: f64,
    pub d: f64,
    pub i_clamp: f64,
    pub antiwindup: bool,
}

/// `rosgraph_msgs/msg/Clock`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Clock {
    pub clock: Time,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`: `child_frame_id`'s pose in `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TFMessage {
    pub transforms: Vec<TransformStamped>,
}

/// `std_msgs/msg/String` (the robot description on ROS 2's `robot_description`).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct StringMessage {
    pub data: String,
}

/// `trajectory_msgs/msg/JointTrajectoryPoint`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    pub effort: Vec<f64>,
    pub time_from_start: Duration,
}

/// `trajectory_msgs/msg/JointTrajectory`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointTrajectory {
    pub header: Header,
    pub joint_names: Vec<String>,
    pub points: Vec<JointTrajectoryPoint>,
}

/// `rcl_interfaces/msg/Log` (what ROS 2 publishes on `/rosout`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Log {
    pub stamp: Time,
    /// 10 debug, 20 info, 30 warn, 40 error, 50 fatal.
    pub level: u8,
    /// The node.
    pub name: String,
    pub msg: String,
    /// Where ROS puts the source file, braco puts the key the line concerns.
    pub file: String,
    pub function: String,
    pub line: u32,
}

/// braco's own messages, for the types with no ROS 2 twin: `braco_msgs/msg/<Type>`, fields
/// as in `braco_msgs` but stamps as `builtin_interfaces/Time`, enums as their JSON strings,
/// options as sequences of at most one element (which is how serde's `Option` serializes in
/// CDR) and lists of lists as sequences of [`JointPositionList`].
pub mod braco {
    use serde::{Deserialize, Serialize};

    use super::{Pose, Time};

    /// `braco_msgs/msg/JointGoal`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct JointGoal {
        pub id: String,
        pub name: Vec<String>,
        pub position: Vec<f64>,
        pub duration: Option<f64>,
    }

    /// `braco_msgs/msg/PoseGoal`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct PoseGoal {
        pub id: String,
        pub position: [f64; 3],
        /// Empty (position only), or x, y, z, w.
        pub orientation: Vec<f64>,
        pub tip: Option<String>,
        pub branch: Option<String>,
        pub cartesian: bool,
        pub duration: Option<f64>,
    }

    /// One solution's joint positions: an element of `MotionResult.solutions`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct JointPositionList {
        pub position: Vec<f64>,
    }

    /// `braco_msgs/msg/MotionResult`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct MotionResult {
        pub stamp: Time,
        pub id: String,
        /// `succeeded`, `rejected`, `timed_out`, `preempted` or `aborted`.
        pub status: String,
        pub message: String,
        pub name: Vec<String>,
        pub commanded: Vec<f64>,
        pub measured: Vec<f64>,
        pub predicted: Pose,
        pub reached: Pose,
        pub position_error: f64,
        pub time_to_settle: f64,
        pub solutions: Vec<JointPositionList>,
    }

    /// `braco_msgs/msg/StepResponse`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct StepResponse {
        pub stamp: Time,
        pub controller: String,
        pub joint: String,
        pub from: f64,
        pub to: f64,
        pub rise_time: f64,
        pub overshoot: f64,
        pub settling_time: f64,
        pub band: f64,
        pub steady_state_error: f64,
        pub settled: bool,
    }

    /// `braco_msgs/msg/JointEfforts` and `braco_msgs/msg/JointPositions`: the hardware
    /// interface's commands, `values` in N·m/N or rad/m.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct JointCommands {
        pub stamp: Time,
        pub step: u64,
        pub name: Vec<String>,
        pub values: Vec<f64>,
    }

    /// `braco_msgs/msg/SceneObject`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct SceneObject {
        pub name: String,
        pub shape: String,
        pub size: Vec<f64>,
        pub pose: Pose,
        pub mesh: String,
    }

    /// `braco_msgs/msg/PlanningScene`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct PlanningScene {
        pub stamp: Time,
        pub frame_id: String,
        pub objects: Vec<SceneObject>,
    }

    /// `braco_msgs/msg/PlanGoal`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct PlanGoal {
        pub id: String,
        pub name: Vec<String>,
        pub position: Vec<f64>,
        /// Empty (a joint goal), or x, y, z.
        pub target: Vec<f64>,
        /// Empty, or x, y, z, w.
        pub orientation: Vec<f64>,
        pub start: Vec<f64>,
        pub seed: u64,
        pub max_iterations: Option<u64>,
        pub time_limit: Option<f64>,
    }

    /// `braco_msgs/msg/TrajectoryGoal`: its via points as a sequence of lists.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct TrajectoryGoal {
        pub id: String,
        pub profile: String,
        pub via: Vec<JointPositionList>,
        pub times: Vec<f64>,
        pub max_velocity: Vec<f64>,
        pub max_acceleration: Vec<f64>,
        pub dt: f64,
    }

    /// `braco_msgs/msg/CollisionCheck`: its configurations as a sequence of lists.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct CollisionCheck {
        pub configurations: Vec<JointPositionList>,
        pub motion: bool,
    }

    /// `braco_msgs/msg/PlanResult`.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct PlanResult {
        pub stamp: Time,
        pub id: String,
        /// As in [`MotionResult`].
        pub status: String,
        pub message: String,
        pub name: Vec<String>,
        pub path: Vec<JointPositionList>,
        pub trajectory: super::JointTrajectory,
        pub iterations: u64,
        pub planning_time: f64,
        pub measured: Vec<f64>,
    }

    /// `braco_msgs/msg/Untyped`: a payload braco could not type, with its Zenoh encoding.
    #[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
    pub struct Untyped {
        pub encoding: String,
        pub data: Vec<u8>,
    }
}

/// One interface: its full name and its own fields, with the interfaces they use.
struct Interface {
    name: &'static str,
    fields: &'static str,
    uses: &'static [&'static str],
}

const INTERFACES: &[Interface] = &[
    Interface { name: "builtin_interfaces/msg/Time", fields: "int32 sec\nuint32 nanosec\n", uses: &[] },
    Interface { name: "builtin_interfaces/msg/Duration", fields: "int32 sec\nuint32 nanosec\n", uses: &[] },
    Interface {
        name: "std_msgs/msg/Header",
        fields: "builtin_interfaces/Time stamp\nstring frame_id\n",
        uses: &["builtin_interfaces/msg/Time"],
    },
    Interface {
        name: "sensor_msgs/msg/JointState",
        fields: "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
        uses: &["std_msgs/msg/Header"],
    },
    Interface { name: "std_msgs/msg/Float64", fields: "float64 data\n", uses: &[] },
    Interface { name: "std_msgs/msg/Bool", fields: "bool data\n", uses: &[] },
    Interface { name: "std_msgs/msg/UInt64", fields: "uint64 data\n", uses: &[] },
    Interface {
        name: "control_msgs/msg/JointControllerState",
        fields: "std_msgs/Header header\nfloat64 set_point\nfloat64 process_value\nfloat64 process_value_dot\n\
                 float64 error\nfloat64 time_step\nfloat64 command\nfloat64 p\nfloat64 i\nfloat64 d\nfloat64 i_clamp\n\
                 bool antiwindup\n",
        uses: &["std_msgs/msg/Header"],
    },
    Interface { name: "rosgraph_msgs/msg/Clock", fields: "builtin_interfaces/Time clock\n", uses: &["builtin_interfaces/msg/Time"] },
    Interface { name: "geometry_msgs/msg/Vector3", fields: "float64 x\nfloat64 y\nfloat64 z\n", uses: &[] },
    Interface { name: "geometry_msgs/msg/Point", fields: "float64 x\nfloat64 y\nfloat64 z\n", uses: &[] },
    Interface { name: "geometry_msgs/msg/Quaternion", fields: "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n", uses: &[] },
    Interface {
        name: "geometry_msgs/msg/Pose",
        fields: "Point position\nQuaternion orientation\n",
        uses: &["geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion"],
    },
    Interface {
        name: "geometry_msgs/msg/PoseStamped",
        fields: "std_msgs/Header header\nPose pose\n",
        uses: &["std_msgs/msg/Header", "geometry_msgs/msg/Pose"],
    },
    Interface {
        name: "geometry_msgs/msg/Transform",
        fields: "Vector3 translation\nQuaternion rotation\n",
        uses: &["geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion"],
    },
    Interface {
        name: "geometry_msgs/msg/TransformStamped",
        fields: "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
        uses: &["std_msgs/msg/Header", "geometry_msgs/msg/Transform"],
    },
    Interface {
        name: "tf2_msgs/msg/TFMessage",
        fields: "geometry_msgs/TransformStamped[] transforms\n",
        uses: &["geometry_msgs/msg/TransformStamped"],
    },
    Interface {
        name: "trajectory_msgs/msg/JointTrajectoryPoint",
        fields: "float64[] positions\nfloat64[] velocities\nfloat64[] accelerations\nfloat64[] effort\n\
                 builtin_interfaces/Duration time_from_start\n",
        uses: &["builtin_interfaces/msg/Duration"],
    },
    Interface {
        name: "trajectory_msgs/msg/JointTrajectory",
        fields: "std_msgs/Header header\nstring[] joint_names\nJointTrajectoryPoint[] points\n",
        uses: &["std_msgs/msg/Header", "trajectory_msgs/msg/JointTrajectoryPoint"],
    },
    Interface {
        name: "rcl_interfaces/msg/Log",
        fields: "byte DEBUG=10\nbyte INFO=20\nbyte WARN=30\nbyte ERROR=40\nbyte FATAL=50\n\
                 builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\nstring function\n\
                 uint32 line\n",
        uses: &["builtin_interfaces/msg/Time"],
    },
    Interface {
        name: "braco_msgs/msg/JointGoal",
        fields: "string id\nstring[] name\nfloat64[] position\nfloat64[<=1] duration\n",
        uses: &[],
    },
    Interface {
        name: "braco_msgs/msg/PoseGoal",
        fields: "string id\nfloat64[3] position\nfloat64[] orientation\nstring[<=1] tip\nstring[<=1] branch\nbool cartesian\n\
                 float64[<=1] duration\n",
        uses: &[],
    },
    Interface { name: "braco_msgs/msg/JointPositionList", fields: "float64[] position\n", uses: &[] },
    Interface {
        name: "braco_msgs/msg/MotionResult",
        fields: "builtin_interfaces/Time stamp\nstring id\nstring status\nstring message\nstring[] name\nfloat64[] commanded\n\
                 float64[] measured\ngeometry_msgs/Pose predicted\ngeometry_msgs/Pose reached\nfloat64 position_error\n\
                 float64 time_to_settle\nJointPositionList[] solutions\n",
        uses: &["builtin_interfaces/msg/Time", "geometry_msgs/msg/Pose", "braco_msgs/msg/JointPositionList"],
    },
    Interface {
        name: "braco_msgs/msg/StepResponse",
        fields: "builtin_interfaces/Time stamp\nstring controller\nstring joint\nfloat64 from\nfloat64 to\nfloat64 rise_time\n\
                 float64 overshoot\nfloat64 settling_time\nfloat64 band\nfloat64 steady_state_error\nbool settled\n",
        uses: &["builtin_interfaces/msg/Time"],
    },
    Interface {
        name: "braco_msgs/msg/JointEfforts",
        fields: "builtin_interfaces/Time stamp\nuint64 step\nstring[] name\nfloat64[] effort\n",
        uses: &["builtin_interfaces/msg/Time"],
    },
    Interface {
        name: "braco_msgs/msg/JointPositions",
        fields: "builtin_interfaces/Time stamp\nuint64 step\nstring[] name\nfloat64[] position\n",
        uses: &["builtin_interfaces/msg/Time"],
    },
    Interface {
        name: "braco_msgs/msg/SceneObject",
        fields: "string name\nstring shape\nfloat64[] size\ngeometry_msgs/Pose pose\nstring mesh\n",
        uses: &["geometry_msgs/msg/Pose"],
    },
    Interface {
        name: "braco_msgs/msg/PlanningScene",
        fields: "builtin_interfaces/Time stamp\nstring frame_id\nSceneObject[] objects\n",
        uses: &["builtin_interfaces/msg/Time", "braco_msgs/msg/SceneObject"],
    },
    Interface {
        name: "braco_msgs/msg/PlanGoal",
        fields: "string id\nstring[] name\nfloat64[] position\nfloat64[] target\nfloat64[] orientation\nfloat64[] start\nuint64 seed\n\
                 uint64[<=1] max_iterations\nfloat64[<=1] time_limit\n",
        uses: &[],
    },
    Interface {
        name: "braco_msgs/msg/PlanResult",
        fields: "builtin_interfaces/Time stamp\nstring id\nstring status\nstring message\nstring[] name\nJointPositionList[] path\n\
                 trajectory_msgs/JointTrajectory trajectory\nuint64 iterations\nfloat64 planning_time\nfloat64[] measured\n",
        uses: &["builtin_interfaces/msg/Time", "braco_msgs/msg/JointPositionList", "trajectory_msgs/msg/JointTrajectory"],
    },
    Interface { name: "braco_msgs/msg/VelocityGoal", fields: "string id\nfloat64[3] linear\nfloat64 duration\n", uses: &[] },
    Interface {
        name: "braco_msgs/msg/Jacobian",
        fields: "string[] name\nfloat64[] position\nfloat64[] matrix\nfloat64 manipulability\nstring message\n",
        uses: &[],
    },
    Interface {
        name: "braco_msgs/msg/TrajectoryGoal",
        fields: "string id\nstring profile\nJointPositionList[] via\nfloat64[] times\nfloat64[] max_velocity\nfloat64[] max_acceleration\n\
                 float64 dt\n",
        uses: &["braco_msgs/msg/JointPositionList"],
    },
    Interface {
        name: "braco_msgs/msg/CollisionCheck",
        fields: "JointPositionList[] configurations\nbool motion\n",
        uses: &["braco_msgs/msg/JointPositionList"],
    },
    Interface { name: "braco_msgs/msg/CollisionReport", fields: "bool[] free\nstring contact\n", uses: &[] },
    Interface { name: "braco_msgs/msg/Untyped", fields: "string encoding\nuint8[] data\n", uses: &[] },
];

/// The separator between the definitions of a `ros2msg` schema, as rosbag2 writes it.
const SEPARATOR: &str = "================================================================================\n";

/// The `ros2msg` schema of a ROS 2 type (`sensor_msgs/msg/JointState`): its fields, then
/// each interface it uses after a separator line and `MSG: pkg/Name`, depth first, each once.
/// `None` for a type braco does not define.
pub fn definition(name: &str) -> Option<String> {
    let top = INTERFACES.iter().find(|i| i.name == name)?;
    let mut text = top.fields.to_string();
    let mut seen = vec![top.name];
    let mut stack: Vec<&str> = top.uses.iter().rev().copied().collect();
    while let Some(used) = stack.pop() {
        if seen.contains(&used) {
            continue;
        }
        seen.push(used);
        let i = INTERFACES.iter().find(|i| i.name == used)?;
        text.push_str(SEPARATOR);
        text.push_str(&format!("MSG: {}\n", used.replacen("/msg/", "/", 1)));
        text.push_str(i.fields);
        stack.extend(i.uses.iter().rev().copied());
    }
    Some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_split_into_seconds_and_nanoseconds() {
        assert_eq!(Time::from_secs(1.25), Time { sec: 1, nanosec: 250_000_000 });
        assert_eq!(Time::from_secs(0.0), Time::default());
        assert_eq!(Time::from_secs(-3.0), Time::default());
        assert_eq!(Time::from_secs(f64::NAN), Time::default());
        assert_eq!(Time::from_secs(1e12).sec, i32::MAX);
        assert!((Time::from_secs(12.345_678_9).as_secs() - 12.345_678_9).abs() < 1e-9);
    }

    #[test]
    fn a_definition_lists_each_interface_it_uses_once() {
        let js = definition("sensor_msgs/msg/JointState").unwrap();
        assert!(js.starts_with("std_msgs/Header header\n"), "{js}");
        assert_eq!(js.matches("MSG: std_msgs/Header\n").count(), 1);
        assert_eq!(js.matches("MSG: builtin_interfaces/Time\n").count(), 1);
        let tf = definition("tf2_msgs/msg/TFMessage").unwrap();
        for used in ["geometry_msgs/TransformStamped", "std_msgs/Header", "geometry_msgs/Transform", "geometry_msgs/Vector3"] {
            assert_eq!(tf.matches(&format!("MSG: {used}\n")).count(), 1, "{used} in\n{tf}");
        }
        assert_eq!(tf.matches("MSG: geometry_msgs/Quaternion\n").count(), 1);
        assert!(definition("sensor_msgs/msg/Imu").is_none());
    }

    #[test]
    fn every_interface_used_is_defined() {
        for i in INTERFACES {
            for used in i.uses {
                assert!(INTERFACES.iter().any(|j| j.name == *used), "{} uses {used}", i.name);
            }
        }
    }
}
