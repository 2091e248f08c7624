//! Loading: files, xacro, `package://`, and conversion from urdf-rs's types.

use std::{
    path::{Path, PathBuf},
    sync::Arc,
};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::{builtin, extras, Geometry, Inertial, Joint, JointKind, Limits, Link, Mimic, Problem, Robot, RobotError, Shape, TriMesh};

/// Where `package://NAME/...` and `$(find NAME)` look: each folder is searched for a
/// subfolder `NAME` (a ROS package: a `package.xml` is recommended, as for ROS).
#[derive(Debug, Clone, Default)]
pub struct SearchPath {
    /// Folders, searched in order.
    pub folders: Vec<PathBuf>,
}

impl SearchPath {
    /// `$BRACO_ROBOT_PATH` (`:`-separated, like `ROS_PACKAGE_PATH`), then
    /// `$ROS_PACKAGE_PATH`, then the built-in robots.
    pub fn from_env() -> Self {
        let mut folders = Vec::new();
        for var in ["BRACO_ROBOT_PATH", "ROS_PACKAGE_PATH"] {
            if let Some(v) = std::env::var_os(var) {
                folders.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
            }
        }
        if let Ok(dir) = builtin::extracted_dir() {
            folders.push(dir);
        }
        SearchPath { folders }
    }

    /// The folder of package `name`, if found.
    pub fn find(&self, name: &str) -> Option<PathBuf> {
        self.folders.iter().map(|f| f.join(name)).find(|p| p.is_dir())
    }

    /// Resolves a mesh URI: `package://pkg/rest`, `file:///abs`, or a path relative to `base`.
    pub fn resolve(&self, uri: &str, base: &Path) -> Result<PathBuf, String> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
            let dir = self.find(pkg).ok_or_else(|| {
                format!(
                    "package `{pkg}` not found in {}; add its parent folder to BRACO_ROBOT_PATH",
                    self.folders.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(":")
                )
            })?;
            Ok(dir.join(rel))
        } else if let Some(abs) = uri.strip_prefix("file://") {
            Ok(PathBuf::from(abs))
        } else {
            Ok(base.join(uri))
        }
    }
}

impl Robot {
    /// A built-in robot by name, or a `.urdf` / `.xacro` file by path.
    pub fn load(name_or_path: &str) -> Result<Robot, RobotError> {
        if builtin::BUILTIN_ROBOTS.iter().any(|b| b.name == name_or_path) {
            return Robot::builtin(name_or_path);
        }
        let path = Path::new(name_or_path);
        if path.exists() {
            return Robot::from_file(path, &SearchPath::from_env());
        }
        Err(RobotError::UnknownRobot { name: name_or_path.to_string() })
    }

    /// This robot if it has no warnings; otherwise its warnings as problems (for
    /// `braco robot check`, where a missing visual mesh must be reported, not drawn around).
    pub fn strict(self) -> Result<Robot, RobotError> {
        if self.warnings.is_empty() {
            Ok(self)
        } else {
            Err(RobotError::Invalid { path: self.source.clone(), problems: self.warnings })
        }
    }

    /// Loads a URDF file, or a xacro file (by its `.xacro` extension) after expanding it.
    pub fn from_file(path: &Path, search: &SearchPath) -> Result<Robot, RobotError> {
        let is_xacro = path.extension().is_some_and(|e| e == "xacro");
        let text = if is_xacro {
            expand_xacro(path, search, &[])?
        } else {
            std::fs::read_to_string(path).map_err(|source| RobotError::Io { path: path.to_path_buf(), source })?
        };
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Robot::from_urdf_str(&text, path, &base, search, !is_xacro)
    }

    /// Builds a robot from URDF text. `path` names it in errors; meshes with relative
    /// paths resolve against `base`; `lines` says whether line numbers refer to the file.
    pub fn from_urdf_str(text: &str, path: &Path, base: &Path, search: &SearchPath, lines: bool) -> Result<Robot, RobotError> {
        let urdf_err = |message: String| RobotError::Urdf { path: path.to_path_buf(), message };
        let doc = roxmltree::Document::parse(text).map_err(|e| urdf_err(e.to_string()))?;
        if !doc.root_element().has_tag_name("robot") {
            return Err(urdf_err(format!("the root element is <{}>, not <robot>", doc.root_element().tag_name().name())));
        }
        let line_of = |tag: &str, name: &str| -> Option<usize> {
            if !lines {
                return None;
            }
            doc.descendants()
                .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
                .map(|n| doc.text_pos_at(n.range().start).row as usize)
        };
        let has_inertial = |name: &str| {
            doc.root_element()
                .children()
                .find(|n| n.has_tag_name("link") && n.attribute("name") == Some(name))
                .is_some_and(|n| n.children().any(|c| c.has_tag_name("inertial")))
        };
        let (transmissions, gazebo_ros_control) = extras::parse(&doc).map_err(urdf_err)?;
        let parsed = urdf_rs::read_from_string(text).map_err(|e| urdf_err(e.to_string()))?;

        let mut problems = Vec::new();
        let mut warnings = Vec::new();
        let mut links: Vec<Link> = Vec::with_capacity(parsed.links.len());
        for l in &parsed.links {
            let element = format!("<link name=\"{}\">", l.name);
            let shape = |origin: &urdf_rs::Pose, geometry: &urdf_rs::Geometry, material: Option<&urdf_rs::Material>, problems: &mut Vec<Problem>| {
                let geometry = convert_geometry(geometry, base, search).map_err(|(what, fix)| {
                    problems.push(Problem { element: element.clone(), line: line_of("link", &l.name), what, fix });
                })?;
                Ok::<_, ()>(Shape {
                    origin: pose(origin),
                    geometry,
                    // An inline colour, else the robot-level <material name> it refers to.
                    color: material.and_then(|m| {
                        m.color.as_ref().or_else(|| parsed.materials.iter().find(|g| g.name == m.name).and_then(|g| g.color.as_ref()))
                    }).map(|c| c.rgba.0),
                })
            };
            let i = &l.inertial.inertia;
            let inertial = has_inertial(&l.name).then(|| Inertial {
                origin: pose(&l.inertial.origin),
                mass: l.inertial.mass.value,
                inertia: Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz),
            });
            // Visuals only draw the arm: a mesh that cannot be read is a warning, and a
            // placeholder box is drawn instead (simulation and kinematics never use visuals).
            let mut visual_problems = Vec::new();
            let visuals = l
                .visual
                .iter()
                .map(|v| {
                    shape(&v.origin, &v.geometry, v.material.as_ref(), &mut visual_problems).unwrap_or_else(|()| {
                        let (origin, size) = placeholder_box(inertial.as_ref());
                        if let Some(p) = visual_problems.last_mut() {
                            p.fix = format!("{}; until then a {:.3} x {:.3} x {:.3} m box is drawn in its place", p.fix, size[0], size[1], size[2]);
                        }
                        Shape { origin, geometry: Geometry::Box { size }, color: Some([1.0, 0.0, 1.0, 0.6]) }
                    })
                })
                .collect();
            warnings.extend(visual_problems);
            let collisions = l.collision.iter().filter_map(|c| shape(&c.origin, &c.geometry, None, &mut problems).ok()).collect();
            links.push(Link {
                name: l.name.clone(),
                inertial,
                visuals,
                collisions,
                parent_joint: None,
                child_joints: Vec::new(),
            });
        }

        let mut joints = Vec::with_capacity(parsed.joints.len());
        for j in &parsed.joints {
            let element = format!("<joint name=\"{}\">", j.name);
            let line = line_of("joint", &j.name);
            let find = |link: &str, role: &str, problems: &mut Vec<Problem>| {
                let id = links.iter().position(|l| l.name == link);
                if id.is_none() {
                    problems.push(Problem {
                        element: element.clone(),
                        line,
                        what: format!("its {role} link `{link}` does not exist"),
                        fix: format!("add <link name=\"{link}\"> or fix the name in <{role} link=\"...\">"),
                    });
                }
                id
            };
            let (Some(parent), Some(child)) = (find(&j.parent.link, "parent", &mut problems), find(&j.child.link, "child", &mut problems)) else {
                continue;
            };
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed => JointKind::Fixed,
                urdf_rs::JointType::Floating => JointKind::Floating,
                urdf_rs::JointType::Planar => JointKind::Planar,
                urdf_rs::JointType::Spherical => {
                    problems.push(Problem { element: element.clone(), line, what: "spherical joints are not URDF 1.0".into(), fix: "use three revolute joints".into() });
                    continue;
                }
            };
            let axis = Vector3::from(j.axis.xyz.0);
            let axis = Unit::try_new(axis, 1e-9).unwrap_or_else(|| {
                if kind.is_movable() {
                    problems.push(Problem { element: element.clone(), line, what: "its axis is zero".into(), fix: "give <axis xyz=\"...\"> a non-zero direction".into() });
                }
                Vector3::x_axis()
            });
            let mut limits = Limits { lower: j.limit.lower, upper: j.limit.upper, effort: j.limit.effort, velocity: j.limit.velocity };
            if kind == JointKind::Continuous {
                limits.lower = f64::NEG_INFINITY;
                limits.upper = f64::INFINITY;
            }
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent,
                child,
                origin: pose(&j.origin),
                axis,
                limits,
                damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
                friction: j.dynamics.as_ref().map_or(0.0, |d| d.friction),
                mimic: j.mimic.as_ref().map(|m| Mimic { joint: m.joint.clone(), multiplier: m.multiplier.unwrap_or(1.0), offset: m.offset.unwrap_or(0.0) }),
            });
        }

        let mut robot = Robot {
            name: parsed.name.clone(),
            source: path.to_path_buf(),
            links,
            joints,
            root: 0,
            transmissions,
            gazebo_ros_control,
            urdf: text.to_string(),
            warnings,
        };
        problems.extend(crate::validate::link_tree(&mut robot, &line_of));
        problems.extend(crate::validate::physics(&robot, &line_of));
        if problems.is_empty() {
            Ok(robot)
        } else {
            Err(RobotError::Invalid { path: path.to_path_buf(), problems })
        }
    }
}

/// Expands a xacro file with xacro-rs; `$(find pkg)` resolves through `search`.
pub fn expand_xacro(path: &Path, search: &SearchPath, args: &[(&str, &str)]) -> Result<String, RobotError> {
    let mut builder = xacro_rs::XacroProcessor::builder()
        .with_extension(Box::new(xacro_rs::extensions::FindExtension::with_search_paths(search.folders.clone())));
    for (k, v) in args {
        builder = builder.with_arg(*k, *v);
    }
    builder.build().run(path).map_err(|e| RobotError::Xacro { path: path.to_path_buf(), message: e.to_string() })
}

/// Where to draw a link whose visual mesh is missing: the box with the link's mass and
/// principal moments (a solid box of sides a, b, c has I_xx = m (b² + c²) / 12, and so on),
/// at its centre of mass; a 5 cm cube at the link origin for a massless link.
fn placeholder_box(inertial: Option<&Inertial>) -> (Isometry3<f64>, [f64; 3]) {
    let Some(inertial) = inertial.filter(|i| i.mass > 0.0) else {
        return (Isometry3::identity(), [0.05; 3]);
    };
    let (ixx, iyy, izz, m) = (inertial.inertia[(0, 0)], inertial.inertia[(1, 1)], inertial.inertia[(2, 2)], inertial.mass);
    let side = |a: f64| (6.0 * a / m).max(0.0).sqrt().max(0.01);
    (inertial.origin, [side(iyy + izz - ixx), side(ixx + izz - iyy), side(ixx + iyy - izz)])
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}

fn convert_geometry(g: &urdf_rs::Geometry, base: &Path, search: &SearchPath) -> Result<Geometry, (String, String)> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Geometry::Box { size: size.0 },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder { radius: *radius, length: *length },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Cylinder { radius: *radius, length: *length },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            let path = search.resolve(filename, base).map_err(|e| (format!("mesh `{filename}`: {e}"), "fix the path or BRACO_ROBOT_PATH".to_string()))?;
            if !path.exists() {
                return Err((format!("mesh `{filename}` not found at {}", path.display()), "fix the filename, or put the mesh there".into()));
            }
            let is_stl = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("stl"));
            if !is_stl {
                return Err((format!("mesh `{filename}` is not an STL file"), "export the mesh as STL".into()));
            }
            let mesh = TriMesh::read_stl(&path, scale).map_err(|e| (format!("mesh `{filename}`: {e}"), "re-export the mesh as STL".into()))?;
            mesh.check_closed().map_err(|e| (format!("mesh `{filename}`: {e}"), "close the mesh in your CAD tool (no holes)".into()))?;
            Geometry::Mesh { uri: filename.clone(), path, scale, mesh: Arc::new(mesh) }
        }
    })
}
