//! The automatic part of a collision model, kept on disk: the spheres of every link and the
//! pairs of links checked against each other (sampled 10 000 times without an SRDF: most of
//! the ~0.3 s a meshed arm's model takes to build), so that the next launch, `braco plan`
//! or test on the same description reads them back in a millisecond.
//!
//! The key is a SHA-256 of everything they depend on: the collision geometry (every shape,
//! every mesh vertex), the joints (origins, axes, limits, mimics), the model's options, and
//! the source of the code that makes them (this crate's `spheres.rs` and `model.rs`), so that
//! a change to any of these is a new entry and an old entry is never read for it. A file that
//! does not parse, or does not fit the robot, is ignored and written again.

use std::path::{Path, PathBuf};

use serde::{de::DeserializeOwned, Serialize};
use sha2::{Digest, Sha256};

use braco_robot::{Geometry, Robot};

/// Where the cache lives: `BRACO_CACHE_DIR`, else `$XDG_CACHE_HOME/braco`, else
/// `~/.cache/braco`; none when there is no home (then nothing is cached).
pub fn default_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("BRACO_CACHE_DIR") {
        return Some(d.into());
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(d).join("braco"));
    }
    std::env::var_os("HOME").filter(|d| !d.is_empty()).map(|h| PathBuf::from(h).join(".cache").join("braco"))
}

/// The file of what is made of `robot`'s collision geometry and joints with `options` (the
/// options in words, as the maker says them), under `dir`.
pub(crate) fn file(dir: &Path, robot: &Robot, options: &str) -> PathBuf {
    let mut h = Sha256::new();
    h.update(include_str!("spheres.rs"));
    h.update(include_str!("model.rs"));
    fn text(h: &mut Sha256, s: &str) {
        h.update((s.len() as u64).to_le_bytes());
        h.update(s.as_bytes());
    }
    text(&mut h, &robot.name);
    text(&mut h, options);
    for j in &robot.joints {
        text(&mut h, &format!("{} {:?} {} {} {:?} {:?} {:?} {:?}", j.name, j.kind, j.parent, j.child, j.origin, j.axis, j.limits, j.mimic));
    }
    for link in &robot.links {
        text(&mut h, &link.name);
        for c in &link.collisions {
            text(&mut h, &format!("{:?}", c.origin));
            match &c.geometry {
                Geometry::Mesh { mesh, scale, .. } => {
                    text(&mut h, &format!("mesh {scale:?} {} {}", mesh.vertices.len(), mesh.triangles.len()));
                    for v in &mesh.vertices {
                        for x in v.coords.iter() {
                            h.update(x.to_le_bytes());
                        }
                    }
                    for t in &mesh.triangles {
                        for i in t {
                            h.update(i.to_le_bytes());
                        }
                    }
                }
                other => text(&mut h, &format!("{other:?}")),
            }
        }
    }
    let digest = h.finalize();
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    dir.join("collision").join(format!("{}-{hex}.json", robot.name))
}

/// What is kept at `file`, if there is one that parses.
pub(crate) fn read<T: DeserializeOwned>(file: &Path) -> Option<T> {
    let text = std::fs::read_to_string(file).ok()?;
    serde_json::from_str(&text).ok()
}

/// Keeps `derived` at `file` (written beside and renamed, so that a reader never sees half a
/// file). A cache that cannot be written is no error: the next build makes it again.
pub(crate) fn write<T: Serialize>(file: &Path, derived: &T) {
    let Some(folder) = file.parent() else { return };
    let Ok(text) = serde_json::to_string(derived) else { return };
    let partial = file.with_extension(format!("json.{}", std::process::id()));
    let written =
        std::fs::create_dir_all(folder).and_then(|()| std::fs::write(&partial, text)).and_then(|()| std::fs::rename(&partial, file));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
}
