//! The built-in robots, embedded in the binary so that they load from any folder.
//!
//! On first use their files are written to a folder under the system's temporary
//! directory (named by a hash of their contents, so versions never mix); from there they
//! load through exactly the same code as a student's own files, and tools that want files
//! (the rerun viewer's URDF loader) can read them.

use std::path::{Path, PathBuf};

use crate::{Robot, RobotError, SearchPath};

/// A robot shipped inside braco.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinRobot {
    /// Its name (`braco robot info arm_model`).
    pub name: &'static str,
    /// One line about it.
    pub description: &'static str,
    /// The file to load, relative to the robots folder.
    pub entry: &'static str,
}

/// Every built-in robot.
pub const BUILTIN_ROBOTS: &[BuiltinRobot] = &[
    BuiltinRobot {
        name: "arm_model",
        description: "the paper's 3-DOF arm (yaw, pitch, pitch), xacro with STL meshes",
        entry: "arm_model/urdf/arm_model.urdf.xacro",
    },
    BuiltinRobot {
        name: "ur5",
        description: "Universal Robots UR5, 6-DOF industrial arm (published DH, masses)",
        entry: "ur5/urdf/ur5.urdf",
    },
    BuiltinRobot {
        name: "panda",
        description: "Franka Emika Panda, 7-DOF redundant arm (Franka DH, Gaz et al. 2019 inertials)",
        entry: "panda/urdf/panda.urdf",
    },
];

macro_rules! files {
    ($($p:literal),* $(,)?) => { &[$(($p, include_bytes!(concat!("../../descriptions/", $p)) as &[u8])),*] };
}

/// Every file of the built-in robots, relative to `robots/descriptions`.
pub(crate) const FILES: &[(&str, &[u8])] = files!(
    "arm_model/package.xml",
    "arm_model/urdf/arm_model.urdf.xacro",
    "arm_model/urdf/macros.xacro",
    "arm_model/meshes/link_00.stl",
    "arm_model/meshes/link_01.stl",
    "arm_model/meshes/link_02.stl",
    "ur5/package.xml",
    "ur5/urdf/ur5.urdf",
    "panda/package.xml",
    "panda/urdf/panda.urdf",
);

/// Names of the built-in robots.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN_ROBOTS.iter().map(|b| b.name).collect()
}

fn content_hash() -> u64 {
    // FNV-1a over names and contents: stable across runs and platforms.
    let mut h: u64 = 0xcbf29ce484222325;
    for (name, bytes) in FILES {
        for b in name.bytes().chain(bytes.iter().copied()) {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    h
}

/// The folder holding the built-in robots' files, written there if missing.
pub(crate) fn extracted_dir() -> Result<PathBuf, RobotError> {
    let dir = std::env::temp_dir().join(format!("braco-robots-{:016x}", content_hash()));
    let done = dir.join(".complete");
    if done.exists() {
        return Ok(dir);
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RobotError::Io { path, source }
    };
    // Write into a fresh folder and rename it into place, so that two processes (or two
    // threads of one) starting at once never see a half-written robot.
    static WRITERS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let writer = WRITERS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.with_extension(format!("tmp{}-{writer}", std::process::id()));
    for (name, bytes) in FILES {
        let path = tmp.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        std::fs::write(&path, bytes).map_err(io(&path))?;
    }
    std::fs::write(tmp.join(".complete"), b"").map_err(io(&tmp))?;
    if std::fs::rename(&tmp, &dir).is_err() {
        // Another process won the race: use its folder. Ours is left over if it cannot be
        // removed; the next run of the same version writes a fresh one.
        if let Err(e) = std::fs::remove_dir_all(&tmp) {
            tracing::debug!("{}: not removed: {e}", tmp.display());
        }
    }
    Ok(dir)
}

impl Robot {
    /// A built-in robot: `arm_model`, `ur5` or `panda`.
    pub fn builtin(name: &str) -> Result<Robot, RobotError> {
        let b = BUILTIN_ROBOTS.iter().find(|b| b.name == name).ok_or_else(|| RobotError::UnknownRobot { name: name.to_string() })?;
        let dir = extracted_dir()?;
        let mut search = SearchPath::from_env();
        search.folders.insert(0, dir.clone());
        let mut robot = Robot::from_file(&dir.join(b.entry), &search)?;
        robot.source = PathBuf::from(format!("builtin:{name}"));
        Ok(robot)
    }
}
