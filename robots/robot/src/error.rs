use std::{fmt, path::PathBuf};

/// What a [`Problem`] stops: the operations that cannot go on with it.
///
/// Kinematics needs the tree, the joints, their axes and limits; the simulator needs masses
/// and inertias too; drawing needs the visual meshes. A problem stops only what needs the
/// part that is wrong, and is a warning for everything else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stops {
    /// Nothing: a warning (the fix says what braco does instead).
    Nothing,
    /// The simulator (and the controllers' gravity compensation): masses, inertias, dynamics.
    Simulation,
    /// Everything: the robot does not load (its tree, joints, axes or limits are wrong).
    Loading,
}

/// One thing wrong with a robot description: where, what, and how to fix it.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// What it stops.
    pub stops: Stops,
    /// The element, as written: `<joint name="00_to_01">`.
    pub element: String,
    /// Line in the file (URDF files; for xacro, the line in the expanded output is not shown).
    pub line: Option<usize>,
    /// What is wrong.
    pub what: String,
    /// What to do.
    pub fix: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        let stops = if self.stops == Stops::Simulation { " (this stops the simulator)" } else { "" };
        write!(f, "{}: {}{stops}; {}", self.element, self.what, self.fix)
    }
}

/// Why a robot could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// xacro expansion failed.
    #[error("{path}: xacro expansion failed: {message}")]
    Xacro {
        /// The xacro file.
        path: PathBuf,
        /// xacro-rs's message.
        message: String,
    },
    /// The XML is not a URDF urdf-rs can read.
    #[error("{path}: not a valid URDF: {message}")]
    Urdf {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The description parses but is not a valid robot.
    #[error("{path}: {} problem(s):\n{}", problems.len(), problems.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Everything wrong, in file order.
        problems: Vec<Problem>,
    },
    /// No built-in robot has this name and no such file exists.
    #[error("`{name}` is neither a built-in robot ({known}) nor a .urdf/.xacro file", known = crate::builtin_names().join(", "))]
    UnknownRobot {
        /// The name given.
        name: String,
    },
    /// The description loads, but has problems that stop the operation asked for
    /// (`braco sim run` with a massless moving link; `robot check --strict` with warnings).
    #[error("{path}: {what}; {} problem(s):\n{}", problems.len(), problems.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
    Unfit {
        /// The file.
        path: PathBuf,
        /// The operation: "the simulator cannot use it".
        what: String,
        /// What stops it.
        problems: Vec<Problem>,
    },
    /// A mesh could not be used.
    #[error("mesh {path}: {reason}")]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}
