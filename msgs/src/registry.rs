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
            other => Err(RegistryError::UnknownType(other.to_string())),
        }
    };
}

/// The schema named in a Zenoh encoding string (`application/postcard;JointState` → `JointState`).
pub fn schema_of(encoding: &str) -> Option<&str> {
    encoding.split_once(';').map(|(_, s)| s).filter(|s| !s.is_empty())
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
pub fn any_to_json(payload: &[u8], encoding: &str) -> Result<Value, String> {
    if let Some(schema) = schema_of(encoding) {
        return to_json(schema, payload, Some(encoding)).map_err(|e| e.to_string());
    }
    let text =
        std::str::from_utf8(payload).map_err(|_| format!("{} bytes of binary with encoding `{encoding}` and no schema", payload.len()))?;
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
}
