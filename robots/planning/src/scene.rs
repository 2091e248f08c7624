//! The obstacles around an arm: boxes, cylinders, spheres, capsules and meshes, each with a
//! name and a pose in the robot's root frame; and the floor.
//!
//! Two files are read: braco's own scene YAML (shapes written as a URDF writes them) and
//! MoveIt's `PlanningScene` message as YAML (as MotionBenchMaker ships its problems), unchanged.

use std::{
    fmt,
    path::{Path, PathBuf},
    sync::Arc,
};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use serde_yaml_ng::Value;

use braco_robot::TriMesh;

/// The name of the floor in every scene that keeps it.
pub const GROUND: &str = "ground";

/// An obstacle's geometry, in its own frame. m.
#[derive(Debug, Clone)]
pub enum Shape {
    /// A box centred on its frame, full side lengths along x, y, z.
    Box {
        /// m.
        size: [f64; 3],
    },
    /// A cylinder along z, centred.
    Cylinder {
        /// m.
        radius: f64,
        /// m, end to end.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// m.
        radius: f64,
    },
    /// A capsule along z, centred: a cylinder of `length` with a half sphere on each end.
    Capsule {
        /// m.
        radius: f64,
        /// m, between the centres of its two end spheres.
        length: f64,
    },
    /// A triangle mesh (vertices in metres, scale applied).
    Mesh {
        /// The file it came from (none for a mesh given inline, as MoveIt's message may).
        file: Option<PathBuf>,
        /// The triangles.
        mesh: Arc<TriMesh>,
    },
    /// Everything below the plane z = 0 of its frame: the floor.
    HalfSpace,
}

impl Shape {
    /// The shape's kind, as a scene file names it.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Sphere { .. } => "sphere",
            Shape::Capsule { .. } => "capsule",
            Shape::Mesh { .. } => "mesh",
            Shape::HalfSpace => "half-space",
        }
    }
}

/// One obstacle.
#[derive(Debug, Clone)]
pub struct Object {
    /// Unique in its scene; what a collision report names.
    pub name: String,
    /// Its geometry.
    pub shape: Shape,
    /// Its frame in the robot's root frame.
    pub pose: Isometry3<f64>,
}

/// The obstacles of a planning problem, in the robot's root frame.
#[derive(Debug, Clone)]
pub struct Scene {
    /// In the order they were added.
    pub objects: Vec<Object>,
}

impl Default for Scene {
    /// The floor only: the simulator's ground, the plane z = 0 of the root frame.
    fn default() -> Self {
        Scene { objects: vec![Scene::ground()] }
    }
}

/// What is wrong with a scene file or a change to a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file cannot be read.
    #[error("cannot read the scene {}: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not YAML, or not the shape of a scene (the message has the line and column).
    #[error("{}: {message}", file.display())]
    Yaml {
        /// The file.
        file: PathBuf,
        /// serde's message, with its line and column.
        message: String,
    },
    /// One object is wrong.
    #[error("{}: object {index} (`{name}`): {problem}", file.display())]
    Object {
        /// The file.
        file: PathBuf,
        /// Its place in the file's list, from 0.
        index: usize,
        /// Its name (empty when it has none).
        name: String,
        /// What is wrong, and what to write instead.
        problem: String,
    },
    /// A size that is not a positive number of metres.
    #[error("{}: object {index} (`{name}`): {source}", file.display())]
    Size {
        /// The file.
        file: PathBuf,
        /// Its place in the file's list, from 0.
        index: usize,
        /// Its name.
        name: String,
        /// Which size.
        #[source]
        source: SizeError,
    },
    /// Two objects with one name.
    #[error("two objects are named `{0}`: give each its own name")]
    Duplicate(String),
    /// No object of that name.
    #[error("the scene has no object `{name}`; it has: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A mesh file that cannot be read.
    #[error("{}: object `{name}`: {source}", file.display())]
    Mesh {
        /// The scene file.
        file: PathBuf,
        /// The object.
        name: String,
        /// Why.
        #[source]
        source: braco_robot::MeshError,
    },
}

impl Scene {
    /// A scene with nothing in it, not even the floor.
    pub fn empty() -> Scene {
        Scene { objects: Vec::new() }
    }

    /// The floor: the half-space below z = 0 of the root frame, named [`GROUND`].
    pub fn ground() -> Object {
        Object { name: GROUND.into(), shape: Shape::HalfSpace, pose: Isometry3::identity() }
    }

    /// Reads a scene file: braco's YAML (a list `objects:`) or MoveIt's `PlanningScene`
    /// (`world: collision_objects:`). A braco scene keeps the floor unless it says
    /// `ground: false`; a MoveIt scene has only what it lists (it has no floor).
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read { file: path.into(), source })?;
        Scene::from_yaml(&text, path)
    }

    /// Reads a scene from YAML text; `file` names it in errors and anchors relative mesh paths.
    pub fn from_yaml(text: &str, file: &Path) -> Result<Scene, SceneError> {
        let yaml = |e: serde_yaml_ng::Error| SceneError::Yaml { file: file.into(), message: e.to_string() };
        let value: Value = serde_yaml_ng::from_str(text).map_err(yaml)?;
        let is_moveit = value.get("world").is_some() || value.get("collision_objects").is_some();
        let scene = if is_moveit {
            moveit::scene(&value, file)?
        } else {
            let spec: SceneFile = serde_yaml_ng::from_str(text).map_err(yaml)?;
            let mut scene = if spec.ground.unwrap_or(true) { Scene::default() } else { Scene::empty() };
            let base = file.parent().unwrap_or(Path::new("."));
            for (index, object) in spec.objects.into_iter().enumerate() {
                scene.objects.push(object.into_object(index, file, base)?);
            }
            scene
        };
        scene.check_names()?;
        Ok(scene)
    }

    fn check_names(&self) -> Result<(), SceneError> {
        let mut seen = std::collections::HashSet::new();
        for o in &self.objects {
            if !seen.insert(o.name.as_str()) {
                return Err(SceneError::Duplicate(o.name.clone()));
            }
        }
        Ok(())
    }

    /// An object by name.
    pub fn get(&self, name: &str) -> Result<&Object, SceneError> {
        self.objects.iter().find(|o| o.name == name).ok_or_else(|| self.unknown(name))
    }

    /// Adds an object, or replaces the one of the same name.
    pub fn insert(&mut self, object: Object) {
        match self.objects.iter_mut().find(|o| o.name == object.name) {
            Some(old) => *old = object,
            None => self.objects.push(object),
        }
    }

    /// Moves an object to a new pose.
    pub fn move_to(&mut self, name: &str, pose: Isometry3<f64>) -> Result<(), SceneError> {
        let unknown = self.unknown(name);
        let object = self.objects.iter_mut().find(|o| o.name == name).ok_or(unknown)?;
        object.pose = pose;
        Ok(())
    }

    /// Removes an object and gives it back.
    pub fn remove(&mut self, name: &str) -> Result<Object, SceneError> {
        let at = self.objects.iter().position(|o| o.name == name).ok_or_else(|| self.unknown(name))?;
        Ok(self.objects.remove(at))
    }

    fn unknown(&self, name: &str) -> SceneError {
        let known = self.objects.iter().map(|o| o.name.as_str()).collect::<Vec<_>>().join(", ");
        SceneError::Unknown { name: name.into(), known: if known.is_empty() { "nothing".into() } else { known } }
    }
}

impl fmt::Display for Scene {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for o in &self.objects {
            let p = o.pose.translation.vector;
            writeln!(f, "{:<16} {:<10} at ({:.3}, {:.3}, {:.3}) m", o.name, o.shape.kind(), p.x, p.y, p.z)?;
        }
        Ok(())
    }
}

/// braco's scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    /// Whether the floor is in the scene (default: yes).
    ground: Option<bool>,
    #[serde(default)]
    objects: Vec<ObjectSpec>,
}

/// One object as braco's scene file writes it: a name, one shape written as a URDF writes
/// its geometry, and an origin as a URDF writes it (`xyz`, `rpy`) or a quaternion.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectSpec {
    name: Option<String>,
    #[serde(rename = "box")]
    box_: Option<BoxSpec>,
    cylinder: Option<RoundSpec>,
    sphere: Option<SphereSpec>,
    capsule: Option<RoundSpec>,
    mesh: Option<MeshSpec>,
    /// m.
    xyz: Option<[f64; 3]>,
    /// rad, roll–pitch–yaw about fixed x, y, z (as URDF).
    rpy: Option<[f64; 3]>,
    /// qx, qy, qz, qw.
    quat: Option<[f64; 4]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxSpec {
    size: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoundSpec {
    radius: f64,
    length: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereSpec {
    radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshSpec {
    /// Relative to the scene file.
    file: PathBuf,
    scale: Option<[f64; 3]>,
}

impl ObjectSpec {
    fn into_object(self, index: usize, file: &Path, base: &Path) -> Result<Object, SceneError> {
        let name = self.name.clone().unwrap_or_default();
        let wrong = |problem: String| SceneError::Object { file: file.into(), index, name: name.clone(), problem };
        if name.is_empty() {
            return Err(wrong("it has no `name:`; every object needs one (a collision is reported by it)".into()));
        }
        let given = [self.box_.is_some(), self.cylinder.is_some(), self.sphere.is_some(), self.capsule.is_some(), self.mesh.is_some()];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(wrong("give exactly one shape: `box: {size: [x, y, z]}`, `cylinder: {radius, length}`, `sphere: {radius}`, `capsule: {radius, length}` or `mesh: {file, scale}`".into()));
        }
        let shape = if let Some(b) = self.box_ {
            Shape::Box { size: b.size }
        } else if let Some(c) = self.cylinder {
            Shape::Cylinder { radius: c.radius, length: c.length }
        } else if let Some(s) = self.sphere {
            Shape::Sphere { radius: s.radius }
        } else if let Some(c) = self.capsule {
            Shape::Capsule { radius: c.radius, length: c.length }
        } else if let Some(m) = self.mesh {
            let path = base.join(&m.file);
            let mesh = TriMesh::read(&path, m.scale.unwrap_or([1.0; 3])).map_err(|source| SceneError::Mesh {
                file: file.into(),
                name: name.clone(),
                source,
            })?;
            Shape::Mesh { file: Some(path), mesh: Arc::new(mesh.mesh) }
        } else {
            unreachable!("exactly one shape was checked above")
        };
        check_sizes(&shape).map_err(|source| SceneError::Size { file: file.into(), index, name: name.clone(), source })?;
        if self.rpy.is_some() && self.quat.is_some() {
            return Err(wrong("give its orientation once: `rpy:` or `quat:`, not both".into()));
        }
        let rotation = match (self.rpy, self.quat) {
            (_, Some([x, y, z, w])) => unit_quaternion(x, y, z, w).map_err(&wrong)?,
            (Some([r, p, y]), None) => UnitQuaternion::from_euler_angles(r, p, y),
            (None, None) => UnitQuaternion::identity(),
        };
        let [x, y, z] = self.xyz.unwrap_or([0.0; 3]);
        Ok(Object { name, shape, pose: Isometry3::from_parts(Translation3::new(x, y, z), rotation) })
    }
}

/// A shape's size that is not a positive, finite number of metres.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SizeError {
    /// A size that is zero, negative or not a number.
    #[error("its {shape} {what} is {value} m; sizes are positive metres")]
    NotPositive {
        /// The shape's kind.
        shape: &'static str,
        /// Which size (`radius`, `length`, `size x`, ...).
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A mesh without triangles.
    #[error("its mesh has no triangles")]
    EmptyMesh,
}

/// Checks that a shape's sizes are positive, finite metres; says which is not.
pub fn check_sizes(shape: &Shape) -> Result<(), SizeError> {
    let sizes: Vec<(&'static str, f64)> = match shape {
        Shape::Box { size } => vec![("size x", size[0]), ("size y", size[1]), ("size z", size[2])],
        Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => vec![("radius", *radius), ("length", *length)],
        Shape::Sphere { radius } => vec![("radius", *radius)],
        Shape::Mesh { mesh, .. } if mesh.triangles.is_empty() => return Err(SizeError::EmptyMesh),
        Shape::Mesh { .. } | Shape::HalfSpace => vec![],
    };
    for (what, value) in sizes {
        // A capsule of length 0 is a sphere, which is fine.
        let ok = value.is_finite() && (value > 0.0 || (what == "length" && value == 0.0 && matches!(shape, Shape::Capsule { .. })));
        if !ok {
            return Err(SizeError::NotPositive { shape: shape.kind(), what, value });
        }
    }
    Ok(())
}

fn unit_quaternion(x: f64, y: f64, z: f64, w: f64) -> Result<UnitQuaternion<f64>, String> {
    let q = Quaternion::new(w, x, y, z);
    let n = q.norm();
    if !n.is_finite() || n < 1e-9 {
        return Err(format!("its quaternion ({x}, {y}, {z}, {w}) has no direction; the identity is (0, 0, 0, 1) as x, y, z, w"));
    }
    Ok(UnitQuaternion::from_quaternion(q))
}

/// MoveIt's `moveit_msgs/PlanningScene` as YAML: `world.collision_objects`, each with an `id`,
/// an optional object `pose`, `primitives` with `primitive_poses` (`shape_msgs/SolidPrimitive`:
/// BOX 1, SPHERE 2, CYLINDER 3, by number or name; CONE refused) and `meshes` with
/// `mesh_poses`. Positions and orientations as maps or as lists (MoveIt writes lists).
mod moveit {
    use super::*;

    pub(super) fn scene(value: &Value, file: &Path) -> Result<Scene, SceneError> {
        let objects = value
            .get("world")
            .and_then(|w| w.get("collision_objects"))
            .or_else(|| value.get("collision_objects"))
            .and_then(Value::as_sequence)
            .cloned()
            .unwrap_or_default();
        let mut scene = Scene::empty();
        for (index, o) in objects.iter().enumerate() {
            let id = o.get("id").and_then(Value::as_str).unwrap_or("").to_string();
            let wrong = |problem: String| SceneError::Object { file: file.into(), index, name: id.clone(), problem };
            if id.is_empty() {
                return Err(wrong("it has no `id`".into()));
            }
            if let Some(op) = o.get("operation").and_then(Value::as_i64) {
                // moveit_msgs/CollisionObject: ADD 0, REMOVE 1, APPEND 2, MOVE 3.
                if op != 0 && op != 2 {
                    return Err(wrong(format!("its operation is {op}; a scene file can only ADD (0) or APPEND (2) objects")));
                }
            }
            let object_pose = match o.get("pose") {
                Some(p) => pose(p).map_err(&wrong)?,
                None => Isometry3::identity(),
            };
            let primitives = seq(o, "primitives");
            let poses = seq(o, "primitive_poses");
            if primitives.len() != poses.len() {
                return Err(wrong(format!(
                    "it has {} primitives and {} primitive_poses; give one pose each",
                    primitives.len(),
                    poses.len()
                )));
            }
            let meshes = seq(o, "meshes");
            let mesh_poses = seq(o, "mesh_poses");
            if meshes.len() != mesh_poses.len() {
                return Err(wrong(format!("it has {} meshes and {} mesh_poses; give one pose each", meshes.len(), mesh_poses.len())));
            }
            let parts = primitives.len() + meshes.len();
            let mut part = 0;
            let mut add = |shape: Shape, at: Isometry3<f64>| -> Result<(), SceneError> {
                check_sizes(&shape).map_err(|source| SceneError::Size { file: file.into(), index, name: id.clone(), source })?;
                // An object of several parts: `id`, `id/1`, `id/2`, ... (MoveIt keeps one id).
                let name = if part == 0 || parts == 1 { id.clone() } else { format!("{id}/{part}") };
                part += 1;
                scene.objects.push(Object { name, shape, pose: object_pose * at });
                Ok(())
            };
            for (p, at) in primitives.iter().zip(&poses) {
                let at = pose(at).map_err(&wrong)?;
                add(primitive(p).map_err(&wrong)?, at)?;
            }
            for (m, at) in meshes.iter().zip(&mesh_poses) {
                let at = pose(at).map_err(&wrong)?;
                add(Shape::Mesh { file: None, mesh: Arc::new(mesh(m).map_err(&wrong)?) }, at)?;
            }
        }
        Ok(scene)
    }

    fn seq(v: &Value, key: &str) -> Vec<Value> {
        v.get(key).and_then(Value::as_sequence).cloned().unwrap_or_default()
    }

    fn number(v: &Value, key: &str) -> Result<f64, String> {
        match v.get(key) {
            None => Ok(0.0),
            Some(x) => x.as_f64().ok_or_else(|| format!("`{key}` is not a number")),
        }
    }

    /// The numbers of a `geometry_msgs` vector or quaternion: a map (`{x: .., y: ..}`, as
    /// `rosmsg` writes) or a list (`[x, y, z]`, as MoveIt's scene YAML writes).
    fn components(v: &Value, keys: &[&str], default: &[f64]) -> Result<Vec<f64>, String> {
        match v {
            Value::Null => Ok(default.to_vec()),
            Value::Sequence(s) if s.len() == keys.len() => {
                s.iter().zip(keys).map(|(x, k)| x.as_f64().ok_or_else(|| format!("`{k}` is not a number"))).collect()
            }
            Value::Sequence(s) => Err(format!("{} numbers where {} ({}) are needed", s.len(), keys.len(), keys.join(", "))),
            _ => keys.iter().zip(default).map(|(k, d)| if v.get(*k).is_some() { number(v, k) } else { Ok(*d) }).collect(),
        }
    }

    fn pose(v: &Value) -> Result<Isometry3<f64>, String> {
        let p = components(v.get("position").unwrap_or(&Value::Null), &["x", "y", "z"], &[0.0; 3])?;
        let o = components(v.get("orientation").unwrap_or(&Value::Null), &["x", "y", "z", "w"], &[0.0, 0.0, 0.0, 1.0])?;
        Ok(Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), unit_quaternion(o[0], o[1], o[2], o[3])?))
    }

    fn primitive(v: &Value) -> Result<Shape, String> {
        // shape_msgs/SolidPrimitive's constants, or their names (MoveIt's YAML writes names).
        let kind = match v.get("type") {
            Some(Value::String(name)) => match name.to_ascii_lowercase().as_str() {
                "box" => 1,
                "sphere" => 2,
                "cylinder" => 3,
                "cone" => 4,
                other => return Err(format!("unknown primitive type `{other}` (box, sphere, cylinder)")),
            },
            Some(t) => t.as_i64().ok_or("a primitive's `type` is neither a number nor a name")?,
            None => return Err("a primitive has no `type`".into()),
        };
        let d: Vec<f64> =
            v.get("dimensions").and_then(Value::as_sequence).map(|s| s.iter().filter_map(Value::as_f64).collect()).unwrap_or_default();
        let need = |n: usize, what: &str| {
            if d.len() < n {
                Err(format!("a {what} primitive needs {n} dimensions, it has {}", d.len()))
            } else {
                Ok(())
            }
        };
        match kind {
            1 => need(3, "BOX").map(|_| Shape::Box { size: [d[0], d[1], d[2]] }),
            2 => need(1, "SPHERE").map(|_| Shape::Sphere { radius: d[0] }),
            // SolidPrimitive: CYLINDER_HEIGHT = 0, CYLINDER_RADIUS = 1.
            3 => need(2, "CYLINDER").map(|_| Shape::Cylinder { radius: d[1], length: d[0] }),
            4 => Err("a CONE (4) primitive is not supported; use a cylinder or a mesh".into()),
            k => Err(format!("unknown primitive type {k} (BOX 1, SPHERE 2, CYLINDER 3)")),
        }
    }

    fn mesh(v: &Value) -> Result<TriMesh, String> {
        let vertices = seq(v, "vertices")
            .iter()
            .map(|p| Ok(nalgebra::Point3::new(number(p, "x")?, number(p, "y")?, number(p, "z")?)))
            .collect::<Result<Vec<_>, String>>()?;
        let triangles = seq(v, "triangles")
            .iter()
            .map(|t| {
                let i: Vec<u32> = t
                    .get("vertex_indices")
                    .and_then(Value::as_sequence)
                    .map(|s| s.iter().filter_map(|x| x.as_u64()).map(|x| x as u32).collect())
                    .unwrap_or_default();
                match i.as_slice() {
                    [a, b, c] if [*a, *b, *c].iter().all(|&k| (k as usize) < vertices.len()) => Ok([*a, *b, *c]),
                    _ => Err(format!("a mesh triangle's vertex_indices {i:?} are not three indices below {}", vertices.len())),
                }
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(TriMesh { vertices, triangles })
    }
}

/// A vector from an array, for the scene's numbers.
pub(crate) fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}
