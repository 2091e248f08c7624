//! Loading: files, xacro, `package://`, and conversion from urdf-rs's types.

use std::{
    path::{Path, PathBuf},
    sync::Arc,
};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::{
    builtin, extras, Geometry, Inertial, Joint, JointKind, Limits, Link, Mimic, Problem, Robot, RobotError, Shape, Stops, TriMesh,
};

/// Where `package://NAME/...` and `$(find NAME)` look: each folder is searched for a
/// subfolder `NAME` (a ROS package: a `package.xml` is recommended, as for ROS).
#[derive(Debug, Clone, Default)]
pub struct SearchPath {
    /// Folders, searched in order.
    pub folders: Vec<PathBuf>,
}

/// A `package://` URI whose package is on no folder of the search path.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("package `{package}` not found in {searched}; add its parent folder to BRACO_ROBOT_PATH")]
pub struct PackageNotFound {
    /// The package named.
    pub package: String,
    /// The folders searched, `:`-separated.
    pub searched: String,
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

    /// The folder of package `name`, found as ROS finds it: a folder on the search path
    /// named `name`, or one whose `package.xml` names it (the folder itself, or one level
    /// below).
    pub fn find(&self, name: &str) -> Option<PathBuf> {
        if let Some(dir) = self.folders.iter().map(|f| f.join(name)).find(|p| p.is_dir()) {
            return Some(dir);
        }
        self.folders.iter().find_map(|f| {
            let below = std::fs::read_dir(f).ok()?.flatten().map(|e| e.path()).filter(|p| p.is_dir());
            std::iter::once(f.clone()).chain(below).find(|dir| package_name(dir).as_deref() == Some(name))
        })
    }

    /// [`SearchPath::find`], then the folders above `base` (a description inside its own
    /// package finds that package without any search path, as colcon's install does), then a
    /// folder named `name` beside the description or above it (`package://meshes/link0.obj`
    /// next to a `meshes/` folder, as VAMP ships its Panda and rerun's URDF loader reads it).
    pub fn find_from(&self, name: &str, base: &Path) -> Option<PathBuf> {
        self.find(name)
            .or_else(|| base.ancestors().find(|dir| package_name(dir).as_deref() == Some(name)).map(Path::to_path_buf))
            .or_else(|| base.ancestors().map(|dir| dir.join(name)).find(|p| p.is_dir()))
    }

    /// Resolves a mesh URI: `package://pkg/rest`, `file:///abs`, or a path relative to `base`.
    pub fn resolve(&self, uri: &str, base: &Path) -> Result<PathBuf, PackageNotFound> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
            let dir = self.find_from(pkg, base).ok_or_else(|| PackageNotFound {
                package: pkg.to_string(),
                searched: self.folders.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(":"),
            })?;
            Ok(dir.join(rel))
        } else if let Some(abs) = uri.strip_prefix("file://") {
            Ok(PathBuf::from(abs))
        } else {
            Ok(base.join(uri))
        }
    }
}

/// The `<name>` in a folder's `package.xml`.
fn package_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = text[start..].find("</name>")?;
    Some(text[start..start + end].trim().to_string())
}

impl Robot {
    /// A built-in robot by name, or a `.urdf` / `.xacro` file by path.
    pub fn load(name_or_path: &str) -> Result<Robot, RobotError> {
        Robot::load_with_args(name_or_path, &[])
    }

    /// [`Robot::load`] with xacro arguments (`hand:=false` on a ROS command line is
    /// `("hand", "false")`); a plain URDF ignores them.
    pub fn load_with_args(name_or_path: &str, args: &[(String, String)]) -> Result<Robot, RobotError> {
        if builtin::BUILTIN_ROBOTS.iter().any(|b| b.name == name_or_path) {
            return Robot::builtin(name_or_path);
        }
        let path = Path::new(name_or_path);
        if path.exists() {
            return Robot::from_file_with_args(path, &SearchPath::from_env(), args);
        }
        Err(RobotError::UnknownRobot { name: name_or_path.to_string() })
    }

    /// This robot if it has no warnings; otherwise its warnings as problems (for
    /// `braco robot check --strict`: a teacher checking a student's URDF).
    pub fn strict(self) -> Result<Robot, RobotError> {
        if self.warnings.is_empty() {
            Ok(self)
        } else {
            Err(RobotError::Invalid { path: self.source.clone(), problems: self.warnings })
        }
    }

    /// The problems that stop the simulator (a moving link without mass, a negative mass,
    /// an inertia that is not positive definite), if any.
    pub fn simulation_problems(&self) -> Vec<&Problem> {
        self.warnings.iter().filter(|p| p.stops == Stops::Simulation).collect()
    }

    /// This robot, or an error listing what stops the simulator from using it.
    pub fn fit_for_simulation(&self) -> Result<(), RobotError> {
        let problems: Vec<Problem> = self.simulation_problems().into_iter().cloned().collect();
        if problems.is_empty() {
            Ok(())
        } else {
            Err(RobotError::Unfit { path: self.source.clone(), what: "the simulator cannot use it".into(), problems })
        }
    }

    /// Loads a URDF file, or a xacro file (by its `.xacro` extension) after expanding it.
    pub fn from_file(path: &Path, search: &SearchPath) -> Result<Robot, RobotError> {
        Robot::from_file_with_args(path, search, &[])
    }

    /// [`Robot::from_file`] with xacro arguments (`name:=value` on a ROS command line).
    pub fn from_file_with_args(path: &Path, search: &SearchPath, args: &[(String, String)]) -> Result<Robot, RobotError> {
        let is_xacro = path.extension().is_some_and(|e| e == "xacro");
        let expanded = if is_xacro {
            let args: Vec<(&str, &str)> = args.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
            expand_xacro_noting(path, search, &args)?
        } else {
            let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io { path: path.to_path_buf(), source })?;
            Expanded { text, missing: Vec::new(), by_python: None }
        };
        let (text, missing) = (expanded.text, expanded.missing);
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut robot = Robot::from_urdf_str(&text, path, &base, search, !is_xacro)?;
        if let Some(why) = expanded.by_python {
            robot.warnings.insert(
                0,
                Problem {
                    stops: Stops::Nothing,
                    element: "<robot>".into(),
                    line: None,
                    what: format!("expanded by PyPI xacro: xacro-rs could not ({})", why.lines().next().unwrap_or(&why)),
                    fix: "nothing to do; braco needs PyPI xacro installed for this file".into(),
                },
            );
        }
        for pkg in missing {
            robot.warnings.insert(
                0,
                Problem {
                    stops: Stops::Nothing,
                    element: format!("$(find {pkg})"),
                    line: None,
                    what: format!("package `{pkg}` is not on the search path, so nothing under it loads (meshes, controller files)"),
                    fix: "add the folder that holds it to BRACO_ROBOT_PATH (a ROS package: a folder with a package.xml naming it)".into(),
                },
            );
        }
        Ok(robot)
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
        let extras = extras::parse(&doc).map_err(urdf_err)?;
        let parsed = urdf_rs::read_from_string(text).map_err(|e| urdf_err(e.to_string()))?;

        let mut problems = Vec::new();
        let mut warnings = Vec::new();
        let mut links: Vec<Link> = Vec::with_capacity(parsed.links.len());
        let mut meshes = MeshCache::default();
        for l in &parsed.links {
            let element = format!("<link name=\"{}\">", l.name);
            let line = line_of("link", &l.name);
            let warn = |what: String, fix: String| Problem { stops: Stops::Nothing, element: element.clone(), line, what, fix };
            let mut shape = |origin: &urdf_rs::Pose,
                             geometry: &urdf_rs::Geometry,
                             material: Option<&urdf_rs::Material>,
                             warnings: &mut Vec<Problem>| {
                let (geometry, open) = meshes.geometry(geometry, base, search).map_err(|(what, fix)| warn(what, fix))?;
                if let Some(w) = open {
                    let w = warn(
                        w,
                        "braco draws and collides it as it is; close it in your CAD tool if you want `braco robot inertia` of it".into(),
                    );
                    // A visual and a collision often share one mesh: say it once.
                    if !warnings.contains(&w) {
                        warnings.push(w);
                    }
                }
                Ok::<_, Problem>(Shape {
                    origin: pose(origin),
                    geometry,
                    // An inline colour, else the robot-level <material name> it refers to.
                    color: material
                        .and_then(|m| {
                            m.color.as_ref().or_else(|| parsed.materials.iter().find(|g| g.name == m.name).and_then(|g| g.color.as_ref()))
                        })
                        .map(|c| c.rgba.0),
                })
            };
            let i = &l.inertial.inertia;
            let inertia = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
            // A zero mass is a massless frame (a tool tip, a sensor mount), as KDL and Gazebo
            // take it; a negative or non-finite one is wrong.
            let declared = has_inertial(&l.name);
            let inertial = (declared && l.inertial.mass.value != 0.0).then(|| Inertial {
                origin: pose(&l.inertial.origin),
                mass: l.inertial.mass.value,
                inertia,
            });
            if declared && l.inertial.mass.value == 0.0 && inertia.iter().any(|v| *v != 0.0) {
                warnings.push(warn(
                    "its mass is 0 but its inertia is not".into(),
                    "braco takes it as a massless frame and ignores the inertia; give it a mass, or zero the inertia".into(),
                ));
            }
            // Visuals only draw the arm: a mesh that cannot be read is a warning, and a
            // placeholder box is drawn instead (simulation and kinematics never use visuals).
            let visuals = l
                .visual
                .iter()
                .map(|v| {
                    shape(&v.origin, &v.geometry, v.material.as_ref(), &mut warnings).unwrap_or_else(|mut p| {
                        let (origin, size) = placeholder_box(inertial.as_ref());
                        p.fix =
                            format!("{}; until then a {:.3} x {:.3} x {:.3} m box is drawn in its place", p.fix, size[0], size[1], size[2]);
                        warnings.push(p);
                        Shape { origin, geometry: Geometry::Box { size }, color: Some([1.0, 0.0, 1.0, 0.6]) }
                    })
                })
                .collect();
            // Collisions only meet the ground plane: one that cannot be read is left out.
            let collisions = l
                .collision
                .iter()
                .filter_map(|c| {
                    shape(&c.origin, &c.geometry, None, &mut warnings)
                        .map_err(|mut p| {
                            p.fix = format!("{}; until then this collision shape is left out", p.fix);
                            warnings.push(p);
                        })
                        .ok()
                })
                .collect();
            links.push(Link { name: l.name.clone(), inertial, visuals, collisions, parent_joint: None, child_joints: Vec::new() });
        }

        let mut joints = Vec::with_capacity(parsed.joints.len());
        for j in &parsed.joints {
            let element = format!("<joint name=\"{}\">", j.name);
            let line = line_of("joint", &j.name);
            let find = |link: &str, role: &str, problems: &mut Vec<Problem>| {
                let id = links.iter().position(|l| l.name == link);
                if id.is_none() {
                    problems.push(Problem {
                        stops: Stops::Loading,
                        element: element.clone(),
                        line,
                        what: format!("its {role} link `{link}` does not exist"),
                        fix: format!("add <link name=\"{link}\"> or fix the name in <{role} link=\"...\">"),
                    });
                }
                id
            };
            let (Some(parent), Some(child)) = (find(&j.parent.link, "parent", &mut problems), find(&j.child.link, "child", &mut problems))
            else {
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
                    problems.push(Problem {
                        stops: Stops::Loading,
                        element: element.clone(),
                        line,
                        what: "spherical joints are not URDF 1.0".into(),
                        fix: "use three revolute joints".into(),
                    });
                    continue;
                }
            };
            let axis = Vector3::from(j.axis.xyz.0);
            let axis = Unit::try_new(axis, 1e-9).unwrap_or_else(|| {
                if kind.is_movable() {
                    problems.push(Problem {
                        stops: Stops::Loading,
                        element: element.clone(),
                        line,
                        what: "its axis is zero".into(),
                        fix: "give <axis xyz=\"...\"> a non-zero direction".into(),
                    });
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
                // A <mimic> on a joint that does not move does nothing (ROS's urdf parser keeps
                // it and nothing reads it; VAMP's panda.urdf has one on each fixed finger).
                mimic: j.mimic.as_ref().filter(|_| kind.is_movable()).map(|m| Mimic {
                    joint: m.joint.clone(),
                    multiplier: m.multiplier.unwrap_or(1.0),
                    offset: m.offset.unwrap_or(0.0),
                }),
            });
            if let (Some(m), false) = (&j.mimic, kind.is_movable()) {
                problems.push(Problem {
                    stops: Stops::Nothing,
                    element: format!("<joint name=\"{}\">", j.name),
                    line,
                    what: format!("it is {} and mimics `{}`: a joint that does not move follows nothing", kind.as_str(), m.joint),
                    fix: "remove its <mimic>, or make it the movable joint it was meant to be".into(),
                });
            }
        }

        let mut robot = Robot {
            name: parsed.name.clone(),
            source: path.to_path_buf(),
            links,
            joints,
            root: 0,
            transmissions: extras.transmissions,
            gazebo_ros_control: extras.gazebo_ros_control,
            ros2_control: extras.ros2_control,
            urdf: text.to_string(),
            warnings,
        };
        problems.extend(crate::validate::link_tree(&mut robot, &line_of));
        problems.extend(crate::validate::physics(&robot, &line_of));
        problems.extend(crate::validate::ros2_control(&robot, lines));
        let (fatal, rest): (Vec<Problem>, Vec<Problem>) = problems.into_iter().partition(|p| p.stops == Stops::Loading);
        robot.warnings.extend(rest);
        if fatal.is_empty() {
            Ok(robot)
        } else {
            Err(RobotError::Invalid { path: path.to_path_buf(), problems: fatal })
        }
    }
}

/// Expands a xacro file with xacro-rs; `$(find pkg)` resolves through `search`, `$(arg)`
/// from `args`, then the file's `<xacro:arg default>`.
pub fn expand_xacro(path: &Path, search: &SearchPath, args: &[(&str, &str)]) -> Result<String, RobotError> {
    expand_xacro_noting(path, search, args).map(|e| e.text)
}

/// A xacro file's expansion, and what to warn about.
pub(crate) struct Expanded {
    /// The URDF.
    pub text: String,
    /// Packages `$(find)` did not find.
    pub missing: Vec<String>,
    /// Why xacro-rs could not expand it, when PyPI xacro did.
    pub by_python: Option<String>,
}

/// What `$(find pkg)` gives for a package that is not on the search path: a folder that
/// does not exist, so that whatever is under it (a mesh, a controller file) is reported
/// where it is used, and the rest of the description still loads.
const NOT_FOUND: &str = "/braco-package-not-found";

/// [`expand_xacro`], with the packages `$(find)` did not find.
pub(crate) fn expand_xacro_noting(path: &Path, search: &SearchPath, args: &[(&str, &str)]) -> Result<Expanded, RobotError> {
    let missing = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let find =
        LenientFind { inner: xacro_rs::extensions::FindExtension::with_search_paths(search.folders.clone()), missing: missing.clone() };
    let mut builder = xacro_rs::XacroProcessor::builder()
        .with_extension(Box::new(find))
        .with_extension(Box::new(xacro_rs::extensions::OptEnvExtension::new()))
        .with_ros_yaml_units()
        .with_compat_all();
    for (k, v) in args {
        builder = builder.with_arg(*k, *v);
    }
    let mut by_python = None;
    let text = builder.build().run(path).or_else(|e| match python_xacro(path, search, args) {
        // What xacro-rs cannot expand (string arithmetic in expressions, xacro:element and
        // xacro:attribute), ROS's own xacro can, where it is installed.
        Some(Ok(text)) => {
            by_python = Some(e.to_string());
            Ok(text)
        }
        Some(Err(python)) => Err(format!("{e}\n(PyPI xacro could not either: {python})")),
        None => {
            Err(format!("{e}\n(xacro-rs cannot expand this; with PyPI xacro installed, `pip install xacro==2.1.1`, braco uses it instead)"))
        }
    });
    let text = text.map_err(|e| {
        let mut message = e;
        if message.contains("argument") {
            message.push_str(" (give it on the command line as NAME:=VALUE, or in a launch file's robot_args)");
        }
        if let Some(pkg) = missing.borrow().first() {
            message.push_str(&format!(
                " (package `{pkg}` was not found by $(find): add the folder that holds it to BRACO_ROBOT_PATH; searched: {})",
                search.folders.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(":")
            ));
        }
        RobotError::Xacro { path: path.to_path_buf(), message }
    })?;
    let missing = missing.borrow().clone();
    Ok(Expanded { text, missing, by_python })
}

/// Expands with PyPI `xacro` (`$BRACO_XACRO`, else `xacro` on the PATH), its `$(find)`
/// answered from `search` and the folders above the file by a stand-in for ROS's package
/// index. None when no such program runs.
fn python_xacro(path: &Path, search: &SearchPath, args: &[(&str, &str)]) -> Option<Result<String, String>> {
    let program = std::env::var_os("BRACO_XACRO").unwrap_or_else(|| "xacro".into());
    // One folder per call: threads of one process may expand at once.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("braco-ament-{}-{call}", std::process::id()));
    let index = dir.join("ament_index_python");
    std::fs::create_dir_all(&index).ok()?;
    std::fs::write(index.join("__init__.py"), "").ok()?;
    std::fs::write(index.join("packages.py"), AMENT_STAND_IN).ok()?;
    let mut folders: Vec<PathBuf> = search.folders.clone();
    folders.extend(path.parent().into_iter().flat_map(Path::ancestors).map(Path::to_path_buf));
    let python_path = std::env::join_paths(
        std::iter::once(dir.clone())
            .chain(std::env::var_os("PYTHONPATH").into_iter().flat_map(|p| std::env::split_paths(&p).collect::<Vec<_>>())),
    )
    .ok()?;
    let folders = std::env::join_paths(&folders).ok()?;
    let out = std::process::Command::new(program)
        .arg(path)
        .args(args.iter().map(|(k, v)| format!("{k}:={v}")))
        .env("PYTHONPATH", python_path)
        .env("BRACO_PACKAGE_FOLDERS", folders)
        .output();
    if let Err(e) = std::fs::remove_dir_all(&dir) {
        tracing::debug!("{}: not removed: {e}", dir.display());
    }
    let out = out.ok()?;
    Some(if out.status.success() {
        String::from_utf8(out.stdout).map_err(|e| e.to_string())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).trim().to_string())
    })
}

/// `ament_index_python.packages` for PyPI xacro without ROS: a package is a folder with a
/// `package.xml` naming it, in or one level below a folder of `$BRACO_PACKAGE_FOLDERS`.
const AMENT_STAND_IN: &str = r#"import os, pathlib, re

class PackageNotFoundError(KeyError):
    pass

def _name(folder):
    try:
        m = re.search(r"<name>\s*([^<\s]+)\s*</name>", (folder / "package.xml").read_text())
        return m.group(1) if m else None
    except OSError:
        return None

def get_package_share_directory(name):
    for root in os.environ.get("BRACO_PACKAGE_FOLDERS", "").split(os.pathsep):
        root = pathlib.Path(root)
        if (root / name).is_dir():
            return str(root / name)
        for folder in [root] + ([p for p in root.iterdir() if p.is_dir()] if root.is_dir() else []):
            if _name(folder) == name:
                return str(folder)
    raise PackageNotFoundError(name)
"#;

/// `$(find pkg)` as ROS resolves it (a folder with a `package.xml` naming `pkg`, on the
/// search path or above the file), that gives [`NOT_FOUND`]`/pkg` instead of failing.
struct LenientFind {
    inner: xacro_rs::extensions::FindExtension,
    missing: std::rc::Rc<std::cell::RefCell<Vec<String>>>,
}

impl xacro_rs::extensions::ExtensionHandler for LenientFind {
    fn resolve(&self, command: &str, args_raw: &str) -> Result<Option<String>, Box<dyn std::error::Error>> {
        match self.inner.resolve(command, args_raw) {
            Err(_) if command == "find" => {
                let pkg = args_raw.trim().to_string();
                let mut missing = self.missing.borrow_mut();
                if !missing.contains(&pkg) {
                    missing.push(pkg.clone());
                }
                Ok(Some(format!("{NOT_FOUND}/{pkg}")))
            }
            other => other,
        }
    }

    fn on_file_change(&self, current_file: Option<&Path>) {
        self.inner.on_file_change(current_file);
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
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

/// Meshes read once per file and scale: a description names the same mesh for a link's
/// visual and collision, and a hand's fingers share theirs.
#[derive(Default)]
struct MeshCache {
    /// By file and scale (as bits).
    read: std::collections::HashMap<(PathBuf, [u64; 3]), CachedMesh>,
}

/// A mesh file as read, and how many of its edges are open.
struct CachedMesh {
    mesh: Arc<TriMesh>,
    parts: Vec<crate::mesh::MeshPart>,
    format: crate::mesh::MeshFormat,
    open_edges: usize,
}

impl MeshCache {
    /// The geometry, and a warning when it is an open mesh; or what is wrong and its fix.
    fn geometry(
        &mut self,
        g: &urdf_rs::Geometry,
        base: &Path,
        search: &SearchPath,
    ) -> Result<(Geometry, Option<String>), (String, String)> {
        Ok(match g {
            urdf_rs::Geometry::Box { size } => (Geometry::Box { size: size.0 }, None),
            urdf_rs::Geometry::Cylinder { radius, length } => (Geometry::Cylinder { radius: *radius, length: *length }, None),
            urdf_rs::Geometry::Capsule { radius, length } => (Geometry::Cylinder { radius: *radius, length: *length }, None),
            urdf_rs::Geometry::Sphere { radius } => (Geometry::Sphere { radius: *radius }, None),
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let scale = scale.map_or([1.0; 3], |s| s.0);
                let path = search
                    .resolve(filename, base)
                    .map_err(|e| (format!("mesh `{filename}`: {e}"), "fix the path or BRACO_ROBOT_PATH".to_string()))?;
                if !path.is_file() {
                    return Err((
                        format!("mesh `{filename}` not found at {}", path.display()),
                        "fix the filename, or put the mesh there".into(),
                    ));
                }
                let key = (path.clone(), scale.map(f64::to_bits));
                if !self.read.contains_key(&key) {
                    let file = TriMesh::read(&path, scale).map_err(|e| {
                        (format!("mesh `{filename}` ({}): {e}", path.display()), "re-export it as STL, COLLADA (.dae) or OBJ".into())
                    })?;
                    let open_edges = file.mesh.open_edges();
                    self.read
                        .insert(key.clone(), CachedMesh { mesh: Arc::new(file.mesh), parts: file.parts, format: file.format, open_edges });
                }
                let m = &self.read[&key];
                let open = m.open_edges;
                let warning =
                    (open > 0).then(|| format!("mesh `{filename}` is not closed: {open} edge(s) are not shared by exactly two triangles"));
                (
                    Geometry::Mesh { uri: filename.clone(), path, scale, mesh: m.mesh.clone(), parts: m.parts.clone(), format: m.format },
                    warning,
                )
            }
        })
    }
}
