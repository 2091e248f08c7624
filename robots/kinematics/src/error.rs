/// What can go wrong building a chain or evaluating it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The tip link does not exist.
    #[error("no link `{link}` in robot `{robot}`; its links are: {known}")]
    UnknownLink {
        /// The link asked for.
        link: String,
        /// The robot.
        robot: String,
        /// Its links.
        known: String,
    },
    /// The chain holds a joint the kinematics cannot handle.
    #[error("joint `{joint}` is {kind}: braco's kinematic chains take revolute, continuous, prismatic and fixed joints")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
    },
    /// A joint vector of the wrong length.
    #[error("expected {expected} joint values ({names}), got {got}")]
    WrongLength {
        /// The chain's joint count.
        expected: usize,
        /// What was given.
        got: usize,
        /// The joint names, in order.
        names: String,
    },
    /// A joint value that is NaN or infinite.
    #[error("joint `{joint}` has the value {value}: give a finite number (rad or m)")]
    NotFinite {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
    },
}
