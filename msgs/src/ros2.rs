//! The keys of the ROS 2 face (`braco run ros2`): ROS 2 topics as Eclipse Zenoh's ROS 2 bridge
//! (`zenoh-bridge-ros2dds`, the `zenoh-plugin-ros2dds` crate) names them on Zenoh, and the
//! bridge's liveliness tokens that announce them.
//!
//! The bridge maps the ROS 2 topic `/a/b` to the key `a/b` under its `namespace`; the face
//! publishes under a prefix of its own ([`DEFAULT_PREFIX`], the bridge started with
//! `namespace: "/ros2"`), so that braco's postcard keys (`arm_model/joint_states`) never meet
//! the CDR ones (`ros2/arm_model/joint_states`). A bridge that discovers a ROS 2 subscriber of
//! `/arm_model/joint_states` listens on the prefixed key only.
//!
//! The bridge learns of a Zenoh publisher or subscriber from a token
//! `@/<zid>/@ros2_lv/MP|MS/<key>/<type>/<qos>` ("/" in the key and the type written "§"; the
//! QoS as `<keyless>:<reliability>:<durability>:<history>,<depth>`, Cyclone DDS's enum values),
//! and then makes the DDS writer or reader at once, with that QoS: `ros2 topic list` lists the
//! topic and a transient-local late joiner gets its last value.
//!
//! ```
//! use braco_msgs::{ros2::{Durability, RosTopic, Role}, Namespace};
//! let ros = RosTopic::new("/arm_model/joint_states", "sensor_msgs/msg/JointState", Durability::Volatile).unwrap();
//! let prefix = Namespace::new("ros2").unwrap();
//! assert_eq!(ros.key(&prefix), "ros2/arm_model/joint_states");
//! assert_eq!(
//!     ros.bridge_token("1f2e", &prefix, Role::Publisher),
//!     "@/1f2e/@ros2_lv/MP/ros2§arm_model§joint_states/sensor_msgs§msg§JointState/:1:0:0,10"
//! );
//! ```

use crate::{NameError, Namespace};

/// The key prefix of the face's topics; start the bridge with `namespace: "/ros2"`.
pub const DEFAULT_PREFIX: &str = "ros2";

/// How long a topic's last value lives (DDS's DURABILITY).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Only subscribers present when it is sent get it (ROS 2's default).
    Volatile,
    /// A subscriber that joins later gets the last value (`/tf_static`, `/robot_description`).
    TransientLocal,
}

/// Which side of a topic the face is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The face publishes it (the bridge makes a DDS writer).
    Publisher,
    /// The face subscribes to it (the bridge makes a DDS reader).
    Subscriber,
}

/// A ROS 2 topic: its full name (`/arm_model/joint_states`), its type
/// (`sensor_msgs/msg/JointState`) and its durability.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosTopic {
    name: String,
    ros_type: &'static str,
    durability: Durability,
}

impl RosTopic {
    /// A topic by its full ROS 2 name, which starts with `/`.
    pub fn new(name: &str, ros_type: &'static str, durability: Durability) -> Result<RosTopic, NameError> {
        let Some(relative) = name.strip_prefix('/') else {
            return Err(NameError { name: name.to_string(), reason: "a full ROS 2 name starts with `/`" });
        };
        crate::name::validate(relative).map_err(|e| NameError { name: name.to_string(), reason: e.reason })?;
        Ok(RosTopic { name: name.to_string(), ros_type, durability })
    }

    /// `<namespace>/<relative>`: a topic in a ROS 2 namespace (`/arm_model`, or `/` for the
    /// global `/tf` and `/clock`).
    pub fn in_namespace(namespace: &str, relative: &str, ros_type: &'static str, durability: Durability) -> Result<RosTopic, NameError> {
        let name = match namespace.trim_end_matches('/') {
            "" => ["", relative].join("/"),
            ns => [ns, relative].join("/"),
        };
        RosTopic::new(&name, ros_type, durability)
    }

    /// The full ROS 2 name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The ROS 2 type.
    pub fn ros_type(&self) -> &'static str {
        self.ros_type
    }

    /// Its durability.
    pub fn durability(&self) -> Durability {
        self.durability
    }

    /// The Zenoh key the bridge carries it on, under `prefix`.
    pub fn key(&self, prefix: &Namespace) -> String {
        crate::name::join(prefix.as_str(), &self.name[1..])
    }

    /// The bridge's liveliness token for this topic's publisher or subscriber in the session
    /// `zid`: reliable, keep the last 10 (ROS 2's default profile), or the last one for a
    /// transient-local topic.
    pub fn bridge_token(&self, zid: &str, prefix: &Namespace, role: Role) -> String {
        let role = match role {
            Role::Publisher => "MP",
            Role::Subscriber => "MS",
        };
        // Cyclone DDS's values: RELIABLE = 1; VOLATILE = 0, TRANSIENT_LOCAL = 1; KEEP_LAST = 0.
        let qos = match self.durability {
            Durability::Volatile => ":1:0:0,10",
            Durability::TransientLocal => ":1:1:0,1",
        };
        let escape = |s: &str| s.replace('/', "§");
        ["@", zid, "@ros2_lv", role, &escape(&self.key(prefix)), &escape(self.ros_type), qos].join("/")
    }
}

/// Every bridge token of a session: what the face's tests and `braco topic list` watch.
pub fn bridge_tokens() -> &'static str {
    "@/*/@ros2_lv/**"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ros_name_must_be_full_and_valid() {
        assert!(RosTopic::new("arm_model/joint_states", "sensor_msgs/msg/JointState", Durability::Volatile).is_err());
        assert!(RosTopic::new("/arm model/x", "std_msgs/msg/Float64", Durability::Volatile).is_err());
        let tf = RosTopic::in_namespace("/", "tf", "tf2_msgs/msg/TFMessage", Durability::Volatile).unwrap();
        assert_eq!(tf.name(), "/tf");
        let latched = RosTopic::new("/tf_static", "tf2_msgs/msg/TFMessage", Durability::TransientLocal).unwrap();
        assert!(latched.bridge_token("z", &Namespace::new("ros2").unwrap(), Role::Publisher).ends_with("/:1:1:0,1"));
    }
}
