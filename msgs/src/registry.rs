//! Messages by type name, for tools that learn the type at run time (`braco topic echo`,
//! `braco topic pub --type`).

use serde_json::Value;

use crate::*;

/// A type name that is not one of [`MESSAGE_TYPES`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RegistryError {
    /// The type is unknown.
    #[error("unknown message type `{0}`; known types: {known}", known = MESSAGE_TYPES.join(", "))]
    UnknownType(String),
    /// The payload did not decode.
    #[error(transparent)]
    Decode(#[from] DecodeError),
    /// Binary bytes with no schema to read them by.
    #[error("{bytes} bytes of binary with encoding `{encoding}` and no schema")]
    Binary {
        /// How many bytes came.
        bytes: usize,
        /// The encoding they came with.
        encoding: String,
    },
}

macro_rules! dispatch {
    ($name:expr, $t:ident => $body:expr) => {
        match $name {
            "Float64" => {
                type $t = Float64;
                $body
            }
            "Bool" => {
                type $t = Bool;
                $body
            }
            "StepResponse" => {
                type $t = StepResponse;
                $body
            }
            "VelocityGoal" => {
                type $t = VelocityGoal;
                $body
            }
            "Jacobian" => {
                type $t = Jacobian;
                $body
            }
            "TrajectoryGoal" => {
                type $t = TrajectoryGoal;
                $body
            }
            "CollisionCheck" => {
                type $t = CollisionCheck;
                $body
            }
            "CollisionReport" => {
                type $t = CollisionReport;
                $body
            }
            "UInt64" => {
                type $t = UInt64;
                $body
            }
            "JointState" => {
                type $t = JointState;
                $body
            }
            "JointEfforts" => {
                type $t = JointEfforts;
                $body
            }
            "JointPositions" => {
                type $t = JointPositions;
                $body
            }
            "JointControllerState" => {
                type $t = JointControllerState;
                $body
            }
            "Point" => {
                type $t = Point;
                $body
            }
            "Quaternion" => {
                type $t = Quaternion;
                $body
            }
            "Pose" => {
                type $t = Pose;
                $body
            }
            "PoseStamped" => {
                type $t = PoseStamped;
                $body
            }
            "LinkPoses" => {
                type $t = LinkPoses;
                $body
            }
            "Clock" => {
                type $t = Clock;
                $body
            }
            "JointGoal" => {
                type $t = JointGoal;
                $body
            }
            "PoseGoal" => {
                type $t = PoseGoal;
                $body
            }
            "MotionResult" => {
                type $t = MotionResult;
                $body
            }
            "JointTrajectoryPoint" => {
                type $t = JointTrajectoryPoint;
                $body
            }
            "JointTrajectory" => {
                type $t = JointTrajectory;
                $body
            }
            "Log" => {
                type $t = Log;
                $body
            }
            "SceneObject" => {
                type $t = SceneObject;
                $body
            }
            "PlanningScene" => {
                type $t = PlanningScene;
                $body
            }
            "PlanGoal" => {
                type $t = PlanGoal;
                $body
            }
            "PlanResult" => {
                type $t = PlanResult;
                $body
            }
            other => Err(RegistryError::UnknownType(other.to_string())),
        }
    };
}

/// The schema named in a Zenoh encoding string (`application/postcard;JointState` → `JointState`).
pub fn schema_of(encoding: &str) -> Option<&str> {
    encoding.split_once(';').map(|(_, s)| s).filter(|s| !s.is_empty())
}

/// The message type a key carries, for a payload that does not name its own (the plain JSON a
/// script sends). `key` is relative to the robot's namespace (`fk/goal`, `joint1_position_controller/command`);
/// `json` is the payload, which tells a trajectory from a setpoint on a controller's `command`.
///
/// Only the keys of the architecture are known; any other gives `None`.
pub fn type_of_key(key: &str, json: &Value) -> Option<&'static str> {
    // The key itself, or its last chunks (`lab/estop` for `estop`): no allocation, since
    // a recorder calls this for every untyped sample.
    let is = |name: &str| key == name || key.strip_suffix(name).is_some_and(|head| head.ends_with('/'));
    macro_rules! fixed {
        ($($topic:expr),*) => {
            $(if is($topic.name()) {
                return Some($topic.type_name());
            })*
        };
    }
    use topics::*;
    fixed!(
        JOINT_STATES,
        HARDWARE_STATE,
        HARDWARE_EFFORT,
        HARDWARE_POSITION,
        TF,
        CLOCK,
        FK_GOAL,
        FK_RESULT,
        IK_GOAL,
        IK_RESULT,
        EE_POSE,
        ROSOUT,
        ESTOP,
        SCENE,
        PLAN_GOAL,
        PLAN_RESULT,
        VELOCITY_GOAL,
        VELOCITY_RESULT
    );
    let (_, leaf) = key.rsplit_once('/')?;
    match leaf {
        "command" if json.get("joint_names").is_some() => Some(JointTrajectory::TYPE),
        "command" => Some(Float64::TYPE),
        "state" => Some(JointControllerState::TYPE),
        "step_response" => Some(StepResponse::TYPE),
        "result" => Some(MotionResult::TYPE),
        _ => None,
    }
}

/// A unit enum's name as serde writes it (`MotionStatus::TimedOut` → `timed_out`, `LogLevel::Warn` → `warn`).
pub fn serde_name(value: impl serde::Serialize) -> String {
    serde_json::to_value(value).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Decodes a payload of the named type and returns it as JSON.
pub fn to_json(type_name: &str, payload: &[u8], encoding: Option<&str>) -> Result<Value, RegistryError> {
    dispatch!(type_name, T => {
        let msg = T::decode(payload, encoding)?;
        Ok(serde_json::to_value(msg).unwrap_or(Value::Null))
    })
}

/// Decodes any payload as JSON: by its postcard schema when it has one; else as JSON text;
/// else an error that says what arrived.
pub fn any_to_json(payload: &[u8], encoding: &str) -> Result<Value, RegistryError> {
    if let Some(schema) = schema_of(encoding) {
        return to_json(schema, payload, Some(encoding));
    }
    let text = std::str::from_utf8(payload).map_err(|_| RegistryError::Binary { bytes: payload.len(), encoding: encoding.to_string() })?;
    Ok(serde_json::from_str(text).unwrap_or_else(|_| Value::String(text.to_string())))
}

/// Builds a message of the named type from JSON and encodes it in `format`.
pub fn encode_json(type_name: &str, value: Value, format: Format) -> Result<Vec<u8>, RegistryError> {
    dispatch!(type_name, T => {
        let msg = T::from_json(value).map_err(|e| DecodeError {
            expected: T::TYPE,
            encoding: JSON_ENCODING.into(),
            reason: format!("wrong JSON shape: {e}"),
        })?;
        Ok(msg.encode(format))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_type_is_dispatched() {
        for t in MESSAGE_TYPES {
            let r = to_json(t, b"{}", Some(JSON_ENCODING));
            assert!(!matches!(r, Err(RegistryError::UnknownType(_))), "{t} is not in the registry");
        }
        assert!(matches!(to_json("Nope", b"", None), Err(RegistryError::UnknownType(_))));
    }

    #[test]
    fn a_script_s_plain_json_is_typed_by_its_key() {
        let v = serde_json::json!({"position": [0.1, 0.2, 0.3]});
        assert_eq!(type_of_key("fk/goal", &v), Some("JointGoal"));
        assert_eq!(type_of_key("ik/goal", &v), Some("PoseGoal"));
        assert_eq!(type_of_key("joint1_position_controller/command", &serde_json::json!(0.5)), Some("Float64"));
        let traj = serde_json::json!({"joint_names": ["a"], "points": []});
        assert_eq!(type_of_key("arm_controller/command", &traj), Some("JointTrajectory"));
        assert_eq!(type_of_key("arm_controller/result", &v), Some("MotionResult"));
        assert_eq!(type_of_key("lab/estop", &serde_json::json!(true)), Some("Bool"));
        assert_eq!(type_of_key("somewhere", &v), None);
        assert_eq!(type_of_key("my/own/topic", &v), None);
    }

    #[test]
    fn unit_enums_are_named_as_their_json() {
        assert_eq!(serde_name(MotionStatus::TimedOut), "timed_out");
        assert_eq!(serde_name(LogLevel::Warn), "warn");
    }
}
