//! braco's ROS 2 face (`braco run ros2`, `ros2` in a launch): an arm's topics as ROS 2 nodes
//! see them, for Eclipse Zenoh's ROS 2 bridge (`zenoh-bridge-ros2dds`) to carry into DDS, and
//! the controllers' commands back.
//!
//! | ROS 2 topic | type | from / to braco |
//! |---|---|---|
//! | `/<ns>/joint_states` | `sensor_msgs/msg/JointState` | ← `P/joint_states` |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | ← `P/joint_states`, a transform per moving joint ([`robot_state`]) |
//! | `/tf_static` (transient local) | `tf2_msgs/msg/TFMessage` | the fixed joints, once |
//! | `/<ns>/robot_description` (transient local) | `std_msgs/msg/String` | the URDF braco loaded |
//! | `/clock` | `rosgraph_msgs/msg/Clock` | ← `P/clock` |
//! | `/<ns>/ee_pose` | `geometry_msgs/msg/PoseStamped` | ← `P/ee_pose` |
//! | `/<ns>/<controller>/joint_trajectory` | `trajectory_msgs/msg/JointTrajectory` | → `P/<controller>/command` (a trajectory controller's) |
//! | `/<ns>/<controller>/command` | `std_msgs/msg/Float64` | → `P/<controller>/command` (a position controller's) |
//!
//! The messages are CDR with ROS 2's own types ([`braco_ros2`], as braco's bags hold them), on
//! the keys the bridge gives those ROS 2 names under a prefix of their own
//! ([`braco_msgs::ros2`]): braco's postcard keys are unchanged. Each topic is announced with
//! the bridge's liveliness token, so the bridge makes its DDS writer or reader at once (and
//! `ros2 topic list` lists it); the transient-local ones are kept in zenoh-ext's publication
//! cache, which the bridge queries for a late joiner (rviz2's RobotModel, started after the arm).
//!
//! A command that is not CDR of its type is reported on `P/rosout` and dropped; the face goes
//! on. The face is what `robot_state_publisher` and the controllers' topics are in a ROS 2
//! system; services and actions are not mirrored (docs/ros2.md says why).

pub mod robot_state;

use std::sync::Arc;

use braco_msgs::ros2::{Durability, Role, RosTopic};
use braco_msgs::{topics, Float64, JointTrajectory, Message, NameError, Namespace, Topic};
use braco_robot::Robot;
use braco_ros2::ros;
use braco_runtime::{Node, Queue};
use tokio::task::JoinHandle;
use zenoh::handlers::FifoChannel;
use zenoh::liveliness::LivelinessToken;
use zenoh_ext::{AdvancedPublisherBuilderExt, CacheConfig, MissDetectionConfig};

pub use robot_state::RobotState;

/// What the face mirrors, and where.
#[derive(Debug, Clone)]
pub struct Ros2Config {
    /// The key prefix of the face's topics, the bridge's `namespace` ([`braco_msgs::ros2::DEFAULT_PREFIX`]).
    pub prefix: Namespace,
    /// The ROS 2 namespace of the arm's own topics (`/arm_model`): braco's namespace.
    pub ros_namespace: String,
    /// Position controllers: `/<ns>/<controller>/command` (`std_msgs/msg/Float64`).
    pub position_controllers: Vec<String>,
    /// Trajectory controllers: `/<ns>/<controller>/joint_trajectory`.
    pub trajectory_controllers: Vec<String>,
}

impl Ros2Config {
    /// The face of the arm in `ns`, under the default prefix, commanding no controller.
    pub fn new(ns: &Namespace) -> Ros2Config {
        Ros2Config {
            prefix: Namespace::new(braco_msgs::ros2::DEFAULT_PREFIX).expect("a valid prefix"),
            ros_namespace: ["", ns.as_str()].join("/"),
            position_controllers: Vec::new(),
            trajectory_controllers: Vec::new(),
        }
    }

    /// Every topic of the face, with the braco key it mirrors, the direction and a word on
    /// what it carries: the table a user reads at start.
    pub fn topics(&self, ns: &Namespace) -> Result<Vec<Mirrored>, NameError> {
        let here = |relative: &str, ros_type, durability| RosTopic::in_namespace(&self.ros_namespace, relative, ros_type, durability);
        let global = |name: &str, ros_type, durability| RosTopic::new(name, ros_type, durability);
        use Durability::*;
        let mut out = vec![
            Mirrored::new(
                here("joint_states", "sensor_msgs/msg/JointState", Volatile)?,
                topics::JOINT_STATES.key(ns),
                Carries::JointStates,
            ),
            Mirrored::new(global("/tf", "tf2_msgs/msg/TFMessage", Volatile)?, topics::JOINT_STATES.key(ns), Carries::Tf),
            Mirrored::new(
                global("/tf_static", "tf2_msgs/msg/TFMessage", TransientLocal)?,
                "the description's fixed joints".into(),
                Carries::TfStatic,
            ),
            Mirrored::new(
                here("robot_description", "std_msgs/msg/String", TransientLocal)?,
                "the description (URDF)".into(),
                Carries::Description,
            ),
            Mirrored::new(global("/clock", "rosgraph_msgs/msg/Clock", Volatile)?, topics::CLOCK.key(ns), Carries::Clock),
            Mirrored::new(here("ee_pose", "geometry_msgs/msg/PoseStamped", Volatile)?, topics::EE_POSE.key(ns), Carries::EePose),
        ];
        for c in &self.trajectory_controllers {
            let ros = here(&[c.as_str(), "joint_trajectory"].join("/"), "trajectory_msgs/msg/JointTrajectory", Volatile)?;
            out.push(Mirrored::new(ros, topics::trajectory_command(c)?.key(ns), Carries::Trajectory(c.clone())));
        }
        for c in &self.position_controllers {
            let ros = here(&[c.as_str(), "command"].join("/"), "std_msgs/msg/Float64", Volatile)?;
            out.push(Mirrored::new(ros, topics::controller_command(c)?.key(ns), Carries::Command(c.clone())));
        }
        Ok(out)
    }
}

/// What a topic of the face carries.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Carries {
    /// The arm's joint states.
    JointStates,
    /// The moving joints' transforms, with each joint state.
    Tf,
    /// The fixed joints' transforms, once.
    TfStatic,
    /// The URDF.
    Description,
    /// Simulated time.
    Clock,
    /// The end effector's pose.
    EePose,
    /// Trajectories for this trajectory controller.
    Trajectory(String),
    /// Setpoints for this position (velocity, effort) controller.
    Command(String),
}

/// One topic of the face.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mirrored {
    /// The ROS 2 topic.
    pub ros: RosTopic,
    /// The braco key it comes from or goes to (or what it is made of).
    pub braco: String,
    /// What it carries.
    pub carries: Carries,
}

impl Mirrored {
    fn new(ros: RosTopic, braco: String, carries: Carries) -> Mirrored {
        Mirrored { ros, braco, carries }
    }

    /// Whether the face publishes it (braco → ROS 2) or takes it (ROS 2 → braco): commands
    /// come in, everything else goes out.
    pub fn role(&self) -> Role {
        match self.carries {
            Carries::Trajectory(_) | Carries::Command(_) => Role::Subscriber,
            _ => Role::Publisher,
        }
    }
}

/// What stops the face from starting.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A controller or namespace that makes no ROS 2 name.
    #[error(transparent)]
    Name(#[from] NameError),
    /// braco's side of a topic.
    #[error(transparent)]
    Runtime(#[from] braco_runtime::Error),
    /// Zenoh refused a declaration.
    #[error("declaring `{key}` on Zenoh: {reason}")]
    Zenoh {
        /// The key.
        key: String,
        /// Zenoh's words.
        reason: String,
    },
}

fn zenoh_error(key: &str) -> impl FnOnce(zenoh::Error) -> Error + '_ {
    move |e| Error::Zenoh { key: key.to_string(), reason: e.to_string() }
}

/// The face's side of one ROS 2 topic: its key, and the bridge's token for it.
struct Face {
    key: String,
    _token: LivelinessToken,
}

impl Face {
    async fn declare(node: &Node, config: &Ros2Config, ros: &RosTopic, role: Role) -> Result<Face, Error> {
        let key = ros.key(&config.prefix);
        let zid = node.session().zid().to_string();
        let token_key = ros.bridge_token(&zid, &config.prefix, role);
        let token = node.session().liveliness().declare_token(token_key.clone()).await.map_err(zenoh_error(&token_key))?;
        Ok(Face { key, _token: token })
    }
}

/// Starts the face of `robot` for `node`'s namespace; the tasks run until aborted.
pub async fn spawn(node: Node, robot: Arc<Robot>, config: Ros2Config) -> Result<Vec<JoinHandle<()>>, Error> {
    let session = node.session().clone();
    let state = RobotState::new(&robot);
    let mut tasks = Vec::new();
    let mut latched = Vec::new();
    let (mut joint_states, mut tf) = (None, None);
    for t in config.topics(node.namespace())? {
        match t.carries {
            Carries::TfStatic => latched.push((t.ros, braco_ros2::cdr(&ros::TFMessage { transforms: state.static_transforms(0.0) }))),
            Carries::Description => latched.push((t.ros, braco_ros2::cdr(&ros::StringMessage { data: robot.urdf.clone() }))),
            Carries::JointStates => joint_states = Some(t.ros),
            Carries::Tf => tf = Some(t.ros),
            Carries::Clock => tasks.push(mirror(&node, &config, &topics::CLOCK, t.ros, |c| braco_ros2::cdr(&ros::Clock::from(c))).await?),
            Carries::EePose => {
                tasks.push(mirror(&node, &config, &topics::EE_POSE, t.ros, |p| braco_ros2::cdr(&ros::PoseStamped::from(p))).await?)
            }
            Carries::Trajectory(c) => tasks.push(
                command(&node, &config, t.ros, topics::trajectory_command(&c)?, |t: ros::JointTrajectory| JointTrajectory::from(t)).await?,
            ),
            Carries::Command(c) => tasks.push(command(&node, &config, t.ros, topics::controller_command(&c)?, |f: Float64| f).await?),
        }
    }

    // Transient local: kept in the publication cache that the bridge queries for late joiners.
    let mut held = Vec::new();
    for (topic, bytes) in latched {
        let face = Face::declare(&node, &config, &topic, Role::Publisher).await?;
        let publisher = session
            .declare_publisher(face.key.clone())
            .cache(CacheConfig::default().max_samples(1))
            // Sequence numbers, not timestamps: a braco session has no clock of its own.
            .sample_miss_detection(MissDetectionConfig::default())
            .publisher_detection()
            .await
            .map_err(zenoh_error(&face.key))?;
        publisher.put(bytes).await.map_err(zenoh_error(&face.key))?;
        held.push((face, publisher));
    }
    tasks.push(tokio::spawn(async move {
        let _held = held;
        std::future::pending::<()>().await
    }));

    // joint_states, and the moving joints' TF with them: one subscription for both.
    if let (Some(joint_states), Some(tf)) = (joint_states, tf) {
        let joint_states = Face::declare(&node, &config, &joint_states, Role::Publisher).await?;
        let tf = Face::declare(&node, &config, &tf, Role::Publisher).await?;
        let mut states = node.subscriber(&topics::JOINT_STATES, Queue::Fifo(256)).await?;
        let (js_pub, tf_pub) = (publisher(&session, &joint_states.key).await?, publisher(&session, &tf.key).await?);
        tasks.push(tokio::spawn(async move {
            let _faces = (joint_states, tf);
            while let Ok(js) = states.recv().await {
                let transforms = state.transforms(&js);
                put(&js_pub, braco_ros2::cdr(&ros::JointState::from(js))).await;
                put(&tf_pub, braco_ros2::cdr(&ros::TFMessage { transforms })).await;
            }
        }));
    }
    Ok(tasks)
}

async fn publisher(session: &zenoh::Session, key: &str) -> Result<zenoh::pubsub::Publisher<'static>, Error> {
    session.declare_publisher(key.to_string()).await.map_err(zenoh_error(key))
}

async fn put(publisher: &zenoh::pubsub::Publisher<'static>, bytes: Vec<u8>) {
    if let Err(e) = publisher.put(bytes).await {
        tracing::warn!("ros2: could not put on `{}`: {e}", publisher.key_expr());
    }
}

/// A braco topic to its ROS 2 twin, message by message.
async fn mirror<B: Message>(
    node: &Node,
    config: &Ros2Config,
    from: &Topic<B>,
    to: RosTopic,
    encode: fn(B) -> Vec<u8>,
) -> Result<JoinHandle<()>, Error> {
    let face = Face::declare(node, config, &to, Role::Publisher).await?;
    let out = publisher(node.session(), &face.key).await?;
    let mut input = node.subscriber(from, Queue::Fifo(256)).await?;
    Ok(tokio::spawn(async move {
        let _face = face;
        while let Ok(m) = input.recv().await {
            put(&out, encode(m)).await;
        }
    }))
}

/// A ROS 2 command topic (CDR of `R`) to a braco controller's command topic.
async fn command<R, B>(node: &Node, config: &Ros2Config, from: RosTopic, to: Topic<B>, convert: fn(R) -> B) -> Result<JoinHandle<()>, Error>
where
    R: serde::de::DeserializeOwned + Send + 'static,
    B: Message,
{
    let face = Face::declare(node, config, &from, Role::Subscriber).await?;
    let input = node.session().declare_subscriber(face.key.clone()).with(FifoChannel::new(64)).await.map_err(zenoh_error(&face.key))?;
    let out = node.publisher(&to).await?;
    let node = node.clone();
    let ros_type = from.ros_type();
    Ok(tokio::spawn(async move {
        let _face = face;
        while let Ok(sample) = input.recv_async().await {
            let bytes = sample.payload().to_bytes();
            match braco_ros2::uncdr::<R>(&bytes) {
                Ok(m) => out.publish(&convert(m)).await,
                Err(e) => {
                    let problem = format!("not a {ros_type} in CDR ({e}); dropped");
                    node.report_bad_input(sample.key_expr().as_str(), &problem).await;
                }
            }
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_face_names_each_controller_s_topic_as_ros_2_does_and_says_where_it_goes() {
        let ns = Namespace::new("lab/alice/arm_model").unwrap();
        let mut config = Ros2Config::new(&ns);
        config.trajectory_controllers.push("arm_controller".into());
        config.position_controllers.push("joint1_position_controller".into());
        let topics = config.topics(&ns).unwrap();
        let find = |name: &str| topics.iter().find(|t| t.ros.name() == name).unwrap_or_else(|| panic!("no {name} in {topics:?}"));
        let js = find("/lab/alice/arm_model/joint_states");
        assert_eq!((js.braco.as_str(), js.role()), ("lab/alice/arm_model/joint_states", Role::Publisher));
        assert_eq!(js.ros.key(&config.prefix), "ros2/lab/alice/arm_model/joint_states");
        assert_eq!(find("/tf_static").ros.durability(), Durability::TransientLocal);
        assert_eq!(find("/lab/alice/arm_model/robot_description").ros.durability(), Durability::TransientLocal);
        let traj = find("/lab/alice/arm_model/arm_controller/joint_trajectory");
        assert_eq!((traj.braco.as_str(), traj.role()), ("lab/alice/arm_model/arm_controller/command", Role::Subscriber));
        assert_eq!(traj.ros.ros_type(), "trajectory_msgs/msg/JointTrajectory");
        let cmd = find("/lab/alice/arm_model/joint1_position_controller/command");
        assert_eq!(cmd.ros.ros_type(), "std_msgs/msg/Float64");
        assert!(cmd
            .ros
            .bridge_token("ab12", &config.prefix, Role::Subscriber)
            .starts_with("@/ab12/@ros2_lv/MS/ros2§lab§alice§arm_model§joint1_position_controller§command/std_msgs§msg§Float64/"));
    }

    #[test]
    fn a_controller_name_that_makes_no_ros_name_is_refused_with_the_name() {
        let ns = Namespace::new("arm_model").unwrap();
        let mut config = Ros2Config::new(&ns);
        config.position_controllers.push("bad name".into());
        let e = config.topics(&ns).unwrap_err();
        assert!(e.to_string().contains("bad name"), "{e}");
    }
}
