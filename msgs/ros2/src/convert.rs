//! One `From` (braco → ROS 2, for writing) and one `TryFrom` (ROS 2 → braco, for reading)
//! per message type. The types that are their own twin (`Float64`, `Bool`, `UInt64`, `Pose`,
//! `Point`, `Quaternion`: the same fields in the same order) need neither.

use braco_msgs as b;

use crate::{ros, WORLD_FRAME};

/// A ROS 2 message whose values braco's type cannot hold.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Unrepresentable(pub String);

/// `$to { f: $from.f, … }` for the fields both types name alike, then the fields given.
macro_rules! same_fields {
    ($from:ident => $($to:ident)::+ { $($f:ident),* $(,)? } $($k:ident: $v:expr),* $(,)?) => {
        $($to)::+ { $($f: $from.$f,)* $($k: $v,)* }
    };
}

fn header(stamp: f64, frame_id: &str) -> ros::Header {
    ros::Header { stamp: ros::Time::from_secs(stamp), frame_id: frame_id.to_string() }
}

impl From<b::JointState> for ros::JointState {
    fn from(j: b::JointState) -> Self {
        ros::JointState { header: header(j.stamp, ""), name: j.name, position: j.position, velocity: j.velocity, effort: j.effort }
    }
}

impl From<ros::JointState> for b::JointState {
    fn from(j: ros::JointState) -> Self {
        b::JointState { stamp: j.header.stamp.as_secs(), name: j.name, position: j.position, velocity: j.velocity, effort: j.effort }
    }
}

impl From<b::JointControllerState> for ros::JointControllerState {
    fn from(s: b::JointControllerState) -> Self {
        same_fields!(s => ros::JointControllerState {
            set_point, process_value, process_value_dot, error, time_step, command, p, i, d, i_clamp, antiwindup,
        } header: header(s.stamp, ""))
    }
}

/// `joint` is not carried (the topic names the controller): it comes back empty.
impl From<ros::JointControllerState> for b::JointControllerState {
    fn from(s: ros::JointControllerState) -> Self {
        same_fields!(s => b::JointControllerState {
            set_point, process_value, process_value_dot, error, time_step, command, p, i, d, i_clamp, antiwindup,
        } stamp: s.header.stamp.as_secs(), joint: String::new())
    }
}

impl From<b::Clock> for ros::Clock {
    fn from(c: b::Clock) -> Self {
        ros::Clock { clock: ros::Time::from_secs(c.clock) }
    }
}

/// `step` is not carried: it comes back 0.
impl From<ros::Clock> for b::Clock {
    fn from(c: ros::Clock) -> Self {
        b::Clock { clock: c.clock.as_secs(), step: 0 }
    }
}

/// Every link a child of [`WORLD_FRAME`]. Reading TF goes through a [`crate::TfTree`], which
/// composes a tree of frames into poses in its root's frame.
impl From<b::LinkPoses> for ros::TFMessage {
    fn from(poses: b::LinkPoses) -> Self {
        let transforms = (poses.name.into_iter().zip(poses.pose))
            .map(|(name, pose)| ros::TransformStamped {
                header: header(poses.stamp, WORLD_FRAME),
                child_frame_id: name,
                transform: ros::Transform { translation: pose.position, rotation: pose.orientation },
            })
            .collect();
        ros::TFMessage { transforms }
    }
}

impl From<b::PoseStamped> for ros::PoseStamped {
    fn from(p: b::PoseStamped) -> Self {
        ros::PoseStamped { header: header(p.stamp, &p.frame_id), pose: p.pose }
    }
}

/// `child_frame_id` is not carried: it comes back empty.
impl From<ros::PoseStamped> for b::PoseStamped {
    fn from(p: ros::PoseStamped) -> Self {
        b::PoseStamped { stamp: p.header.stamp.as_secs(), frame_id: p.header.frame_id, child_frame_id: String::new(), pose: p.pose }
    }
}

impl From<b::JointTrajectoryPoint> for ros::JointTrajectoryPoint {
    fn from(p: b::JointTrajectoryPoint) -> Self {
        ros::JointTrajectoryPoint {
            positions: p.positions,
            velocities: p.velocities,
            accelerations: p.accelerations,
            effort: p.effort,
            time_from_start: ros::Time::from_secs(p.time_from_start),
        }
    }
}

impl From<ros::JointTrajectoryPoint> for b::JointTrajectoryPoint {
    fn from(p: ros::JointTrajectoryPoint) -> Self {
        b::JointTrajectoryPoint {
            positions: p.positions,
            velocities: p.velocities,
            accelerations: p.accelerations,
            effort: p.effort,
            time_from_start: p.time_from_start.as_secs(),
        }
    }
}

impl From<b::JointTrajectory> for ros::JointTrajectory {
    fn from(t: b::JointTrajectory) -> Self {
        ros::JointTrajectory {
            header: header(t.stamp, ""),
            joint_names: t.joint_names,
            points: t.points.into_iter().map(Into::into).collect(),
        }
    }
}

impl From<ros::JointTrajectory> for b::JointTrajectory {
    fn from(t: ros::JointTrajectory) -> Self {
        b::JointTrajectory {
            stamp: t.header.stamp.as_secs(),
            joint_names: t.joint_names,
            points: t.points.into_iter().map(Into::into).collect(),
        }
    }
}

/// Levels as rcl's (10, 20, 30, 40); the key goes in `file`.
impl From<b::Log> for ros::Log {
    fn from(l: b::Log) -> Self {
        let level = match l.level {
            b::LogLevel::Debug => 10,
            b::LogLevel::Info => 20,
            b::LogLevel::Warn => 30,
            b::LogLevel::Error => 40,
        };
        ros::Log { stamp: ros::Time::from_secs(l.stamp), level, name: l.node, msg: l.msg, file: l.key, function: String::new(), line: 0 }
    }
}

/// rcl's levels in between (and FATAL, 50) go to the nearest braco level at or above them.
impl From<ros::Log> for b::Log {
    fn from(l: ros::Log) -> Self {
        let level = match l.level {
            0..=10 => b::LogLevel::Debug,
            11..=20 => b::LogLevel::Info,
            21..=30 => b::LogLevel::Warn,
            _ => b::LogLevel::Error,
        };
        b::Log { stamp: l.stamp.as_secs(), level, node: l.name, key: l.file, msg: l.msg }
    }
}

impl From<b::JointGoal> for ros::braco::JointGoal {
    fn from(g: b::JointGoal) -> Self {
        ros::braco::JointGoal { id: g.id, name: g.name, position: g.position, duration: g.duration }
    }
}

impl From<ros::braco::JointGoal> for b::JointGoal {
    fn from(g: ros::braco::JointGoal) -> Self {
        b::JointGoal { id: g.id, name: g.name, position: g.position, duration: g.duration }
    }
}

/// A position-only goal's orientation is an empty sequence.
impl From<b::PoseGoal> for ros::braco::PoseGoal {
    fn from(g: b::PoseGoal) -> Self {
        ros::braco::PoseGoal {
            id: g.id,
            position: g.position,
            orientation: g.orientation.map(Vec::from).unwrap_or_default(),
            tip: g.tip,
            branch: g.branch,
            cartesian: g.cartesian,
            duration: g.duration,
        }
    }
}

impl TryFrom<ros::braco::PoseGoal> for b::PoseGoal {
    type Error = Unrepresentable;
    fn try_from(g: ros::braco::PoseGoal) -> Result<Self, Unrepresentable> {
        let orientation = match g.orientation.as_slice() {
            [] => None,
            &[x, y, z, w] => Some([x, y, z, w]),
            other => return Err(Unrepresentable(format!("an orientation of {} numbers (0 or 4)", other.len()))),
        };
        Ok(b::PoseGoal {
            id: g.id,
            position: g.position,
            orientation,
            tip: g.tip,
            branch: g.branch,
            cartesian: g.cartesian,
            duration: g.duration,
        })
    }
}

/// The status as its JSON name (`succeeded`, `timed_out`, …).
impl From<b::MotionResult> for ros::braco::MotionResult {
    fn from(r: b::MotionResult) -> Self {
        same_fields!(r => ros::braco::MotionResult {
            id, message, name, commanded, measured, predicted, reached, position_error, time_to_settle,
        }
            stamp: ros::Time::from_secs(r.stamp),
            status: b::registry::serde_name(r.status),
            solutions: r.solutions.into_iter().map(|position| ros::braco::JointPositionList { position }).collect(),
        )
    }
}

impl TryFrom<ros::braco::MotionResult> for b::MotionResult {
    type Error = Unrepresentable;
    fn try_from(r: ros::braco::MotionResult) -> Result<Self, Unrepresentable> {
        let status = serde_json::from_value(serde_json::Value::String(r.status.clone()))
            .map_err(|_| Unrepresentable(format!("status `{}` is not one of braco's", r.status)))?;
        Ok(same_fields!(r => b::MotionResult {
            id, message, name, commanded, measured, predicted, reached, position_error, time_to_settle,
        }
            stamp: r.stamp.as_secs(),
            status: status,
            solutions: r.solutions.into_iter().map(|s| s.position).collect(),
        ))
    }
}

impl From<b::StepResponse> for ros::braco::StepResponse {
    fn from(r: b::StepResponse) -> Self {
        same_fields!(r => ros::braco::StepResponse {
            controller, joint, from, to, rise_time, overshoot, settling_time, band, steady_state_error, settled,
        } stamp: ros::Time::from_secs(r.stamp))
    }
}

impl From<ros::braco::StepResponse> for b::StepResponse {
    fn from(r: ros::braco::StepResponse) -> Self {
        same_fields!(r => b::StepResponse {
            controller, joint, from, to, rise_time, overshoot, settling_time, band, steady_state_error, settled,
        } stamp: r.stamp.as_secs())
    }
}

/// braco's efforts and positions are one ROS 2 type, `braco_msgs/msg/JointCommands`, whose
/// `values` is the one field they name differently.
macro_rules! joint_commands {
    ($t:ident, $values:ident) => {
        impl From<b::$t> for ros::braco::JointCommands {
            fn from(m: b::$t) -> Self {
                ros::braco::JointCommands { stamp: ros::Time::from_secs(m.stamp), step: m.step, name: m.name, values: m.$values }
            }
        }

        impl From<ros::braco::JointCommands> for b::$t {
            fn from(c: ros::braco::JointCommands) -> Self {
                b::$t { stamp: c.stamp.as_secs(), step: c.step, name: c.name, $values: c.values }
            }
        }
    };
}
joint_commands!(JointEfforts, effort);
joint_commands!(JointPositions, position);

impl From<b::SceneObject> for ros::braco::SceneObject {
    fn from(o: b::SceneObject) -> Self {
        same_fields!(o => ros::braco::SceneObject { name, shape, size, pose, mesh })
    }
}

impl From<ros::braco::SceneObject> for b::SceneObject {
    fn from(o: ros::braco::SceneObject) -> Self {
        same_fields!(o => b::SceneObject { name, shape, size, pose, mesh })
    }
}

impl From<b::PlanningScene> for ros::braco::PlanningScene {
    fn from(s: b::PlanningScene) -> Self {
        ros::braco::PlanningScene {
            stamp: ros::Time::from_secs(s.stamp),
            frame_id: s.frame_id,
            objects: s.objects.into_iter().map(Into::into).collect(),
        }
    }
}

impl From<ros::braco::PlanningScene> for b::PlanningScene {
    fn from(s: ros::braco::PlanningScene) -> Self {
        b::PlanningScene { stamp: s.stamp.as_secs(), frame_id: s.frame_id, objects: s.objects.into_iter().map(Into::into).collect() }
    }
}

impl From<b::PlanGoal> for ros::braco::PlanGoal {
    fn from(g: b::PlanGoal) -> Self {
        same_fields!(g => ros::braco::PlanGoal { id, name, position, start, seed, max_iterations, time_limit }
            target: g.target.map(|t| t.to_vec()).unwrap_or_default(),
            orientation: g.orientation.map(|o| o.to_vec()).unwrap_or_default(),
        )
    }
}

impl TryFrom<ros::braco::PlanGoal> for b::PlanGoal {
    type Error = Unrepresentable;
    fn try_from(g: ros::braco::PlanGoal) -> Result<Self, Unrepresentable> {
        let target = match g.target.as_slice() {
            [] => None,
            &[x, y, z] => Some([x, y, z]),
            other => return Err(Unrepresentable(format!("a target of {} numbers (0 or 3)", other.len()))),
        };
        let orientation = match g.orientation.as_slice() {
            [] => None,
            &[x, y, z, w] => Some([x, y, z, w]),
            other => return Err(Unrepresentable(format!("an orientation of {} numbers (0 or 4)", other.len()))),
        };
        Ok(
            same_fields!(g => b::PlanGoal { id, name, position, start, seed, max_iterations, time_limit } target: target, orientation: orientation),
        )
    }
}

/// The status as its JSON name, as in a `MotionResult`.
impl From<b::PlanResult> for ros::braco::PlanResult {
    fn from(r: b::PlanResult) -> Self {
        same_fields!(r => ros::braco::PlanResult { id, message, name, iterations, planning_time, measured }
            stamp: ros::Time::from_secs(r.stamp),
            status: b::registry::serde_name(r.status),
            path: r.path.into_iter().map(|position| ros::braco::JointPositionList { position }).collect(),
            trajectory: r.trajectory.into(),
        )
    }
}

impl TryFrom<ros::braco::PlanResult> for b::PlanResult {
    type Error = Unrepresentable;
    fn try_from(r: ros::braco::PlanResult) -> Result<Self, Unrepresentable> {
        let status = serde_json::from_value(serde_json::Value::String(r.status.clone()))
            .map_err(|_| Unrepresentable(format!("status `{}` is not one of braco's", r.status)))?;
        Ok(same_fields!(r => b::PlanResult { id, message, name, iterations, planning_time, measured }
            stamp: r.stamp.as_secs(),
            status: status,
            path: r.path.into_iter().map(|s| s.position).collect(),
            trajectory: r.trajectory.into(),
        ))
    }
}

impl From<b::TrajectoryGoal> for ros::braco::TrajectoryGoal {
    fn from(g: b::TrajectoryGoal) -> Self {
        same_fields!(g => ros::braco::TrajectoryGoal { id, profile, times, max_velocity, max_acceleration, dt }
            via: g.via.into_iter().map(|position| ros::braco::JointPositionList { position }).collect(),
        )
    }
}

impl From<ros::braco::TrajectoryGoal> for b::TrajectoryGoal {
    fn from(g: ros::braco::TrajectoryGoal) -> Self {
        same_fields!(g => b::TrajectoryGoal { id, profile, times, max_velocity, max_acceleration, dt }
            via: g.via.into_iter().map(|l| l.position).collect(),
        )
    }
}

impl From<b::CollisionCheck> for ros::braco::CollisionCheck {
    fn from(c: b::CollisionCheck) -> Self {
        ros::braco::CollisionCheck {
            configurations: c.configurations.into_iter().map(|position| ros::braco::JointPositionList { position }).collect(),
            motion: c.motion,
        }
    }
}

impl From<ros::braco::CollisionCheck> for b::CollisionCheck {
    fn from(c: ros::braco::CollisionCheck) -> Self {
        b::CollisionCheck { configurations: c.configurations.into_iter().map(|l| l.position).collect(), motion: c.motion }
    }
}
