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

/// Joint values given by name (a goal, a joint state) that do not make the chain's vector.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum JointOrderError {
    /// Values without names, not one per chain joint.
    #[error("expected {expected} positions ({names}), got {got}")]
    WrongCount {
        /// The chain's joint count.
        expected: usize,
        /// The chain's joints, in order.
        names: String,
        /// How many values came.
        got: usize,
    },
    /// Not one name per value.
    #[error("{names} names but {values} {what}")]
    NamesAndValues {
        /// How many names came.
        names: usize,
        /// How many values came.
        values: usize,
        /// `positions` (a goal) or `values` (a joint state).
        what: &'static str,
    },
    /// A name the chain does not have.
    #[error("no joint `{joint}` in the chain; its joints are: {known}")]
    UnknownJoint {
        /// As given.
        joint: String,
        /// The chain's joints.
        known: String,
    },
    /// A chain joint the names leave out.
    #[error("joint `{joint}` is missing from the {from}")]
    Missing {
        /// The chain's joint.
        joint: String,
        /// `goal` or `joint state`.
        from: &'static str,
    },
}
