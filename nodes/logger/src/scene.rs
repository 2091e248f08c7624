//! One robot in the recording: its entity tree, its visuals, its link transforms, its
//! end-effector path. Plain functions of a [`Robot`] and of message values; no Zenoh.

use std::sync::Arc;

use braco_msgs::{LinkPoses, PlanningScene, Pose};
use braco_robot::{Geometry, LinkId, Robot, Shape};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rerun::{EntityPath, EntityPathPart, RecordingStream, RecordingStreamResult};

/// Colour of a visual without a URDF `<material><color>`: light grey.
const DEFAULT_COLOR: [f64; 4] = [0.75, 0.75, 0.78, 1.0];
/// The end-effector path keeps this many points (older ones are dropped).
const TRAIL_POINTS: usize = 4000;
/// A new path point once the end effector has moved this far, m.
const TRAIL_STEP: f64 = 0.002;
/// The path is logged at most this often, s of simulated time.
const TRAIL_PERIOD: f64 = 0.05;

/// A robot's entities under its namespace.
pub struct Scene {
    robot: Arc<Robot>,
    /// The namespace's entity root.
    root: EntityPath,
    /// Each link's entity, nested as the URDF tree.
    links: Vec<EntityPath>,
    /// Each link's parent link.
    parents: Vec<Option<LinkId>>,
    /// The link whose path is drawn.
    ee: LinkId,
    trail: Vec<[f32; 3]>,
    trail_logged_at: f64,
    trail_dirty: bool,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene").finish_non_exhaustive()
    }
}

/// Appends `/`-separated parts to an entity path (each part escaped as needed).
pub fn child(path: &EntityPath, parts: &str) -> EntityPath {
    let mut out = path.clone();
    for part in parts.split('/').filter(|p| !p.is_empty()) {
        out = out.join(&EntityPath::from(vec![EntityPathPart::new(part)]));
    }
    out
}

/// An isometry as a rerun transform (f32: rerun's precision).
pub fn transform(iso: &Isometry3<f64>) -> rerun::Transform3D {
    let t = iso.translation.vector;
    let q = iso.rotation.coords; // x, y, z, w
    rerun::Transform3D::from_translation_rotation(
        [t.x as f32, t.y as f32, t.z as f32],
        rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32]),
    )
}

/// A pose message as an isometry; `None` if it has a non-finite value or a zero quaternion.
pub fn isometry(p: &Pose) -> Option<Isometry3<f64>> {
    let o = &p.orientation;
    let q = Quaternion::new(o.w, o.x, o.y, o.z);
    let finite = [p.position.x, p.position.y, p.position.z, o.x, o.y, o.z, o.w].iter().all(|v| v.is_finite());
    if !finite || q.norm() < 1e-9 {
        return None;
    }
    Some(Isometry3::from_parts(Translation3::new(p.position.x, p.position.y, p.position.z), UnitQuaternion::from_quaternion(q)))
}

fn rgba(c: [f64; 4]) -> rerun::Color {
    let u = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    rerun::Color::from_unmultiplied_rgba(u(c[0]), u(c[1]), u(c[2]), u(c[3]))
}

impl Scene {
    /// The entity tree of `robot` under `namespace`.
    pub fn new(namespace: &str, robot: Arc<Robot>) -> Scene {
        let root = child(&EntityPath::root(), namespace);
        let base = child(&root, "robot");
        let mut links = vec![base.clone(); robot.links.len()];
        let mut parents = vec![None; robot.links.len()];
        let mut stack = vec![(robot.root, base)];
        while let Some((link, parent_path)) = stack.pop() {
            let path = child(&parent_path, &robot.links[link].name);
            for &j in &robot.links[link].child_joints {
                let c = robot.joints[j].child;
                parents[c] = Some(link);
                stack.push((c, path.clone()));
            }
            links[link] = path;
        }
        let ee = robot.end_effector();
        Scene { robot, root, links, parents, ee, trail: Vec::new(), trail_logged_at: f64::NEG_INFINITY, trail_dirty: false }
    }

    /// The namespace's entity root.
    pub fn root(&self) -> &EntityPath {
        &self.root
    }

    /// A link's entity.
    pub fn link_path(&self, link: LinkId) -> &EntityPath {
        &self.links[link]
    }

    /// The robot drawn.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Logs what does not change: the axes convention, every link's visuals, the robot at
    /// its zero pose. Call it again after a viewer reconnects.
    pub fn log_static(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        rec.log_static(self.root.clone(), &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        for (id, link) in self.robot.links.iter().enumerate() {
            for (i, shape) in link.visuals.iter().enumerate() {
                let path = child(&self.links[id], &format!("visual_{i}"));
                rec.log_static(path.clone(), &transform(&shape.origin))?;
                log_shape(rec, &path, shape)?;
            }
        }
        Ok(())
    }

    /// Every link's pose from a `P/tf` message (poses in the root frame), in link order;
    /// the names it does not know are returned too, for a report.
    pub fn poses_from_tf(&self, msg: &LinkPoses) -> (Vec<Option<Isometry3<f64>>>, Vec<String>) {
        let mut poses = vec![None; self.robot.links.len()];
        let mut unknown = Vec::new();
        for (name, pose) in msg.name.iter().zip(&msg.pose) {
            match (self.robot.link_id(name), isometry(pose)) {
                (Some(id), Some(iso)) => poses[id] = Some(iso),
                _ => unknown.push(name.clone()),
            }
        }
        (poses, unknown)
    }

    /// Logs each link's transform relative to its parent link, from poses in the root frame,
    /// and extends the end-effector path. Links without a pose keep their last one.
    pub fn log_link_poses(&mut self, rec: &RecordingStream, t: f64, poses: &[Option<Isometry3<f64>>]) -> RecordingStreamResult<()> {
        for (id, pose) in poses.iter().enumerate() {
            let Some(pose) = pose else { continue };
            let relative = match self.parents[id] {
                Some(p) => match &poses[p] {
                    Some(parent) => parent.inverse() * pose,
                    None => continue,
                },
                None => *pose,
            };
            rec.log(self.links[id].clone(), &transform(&relative))?;
        }
        if let Some(ee) = poses.get(self.ee).copied().flatten() {
            self.extend_trail(rec, t, ee.translation.vector)?;
        }
        Ok(())
    }

    fn extend_trail(&mut self, rec: &RecordingStream, t: f64, p: Vector3<f64>) -> RecordingStreamResult<()> {
        let p = [p.x as f32, p.y as f32, p.z as f32];
        let moved = self.trail.last().is_none_or(|l| {
            let d = Vector3::new((p[0] - l[0]) as f64, (p[1] - l[1]) as f64, (p[2] - l[2]) as f64);
            d.norm() >= TRAIL_STEP
        });
        if moved {
            if self.trail.len() >= TRAIL_POINTS {
                self.trail.drain(..TRAIL_POINTS / 2);
            }
            self.trail.push(p);
            self.trail_dirty = true;
        }
        if self.trail_dirty && (t - self.trail_logged_at >= TRAIL_PERIOD || t < self.trail_logged_at) {
            rec.log(
                child(&self.root, "ee/path"),
                &rerun::LineStrips3D::new([self.trail.clone()]).with_colors([rerun::Color::from_rgb(255, 140, 0)]).with_radii([0.004]),
            )?;
            self.trail_logged_at = t;
            self.trail_dirty = false;
        }
        Ok(())
    }

    /// A marker at a goal position (root frame, m) with a label: green, at `P/ee/goal`.
    pub fn log_goal(&self, rec: &RecordingStream, position: Point3<f64>, label: &str) -> RecordingStreamResult<()> {
        self.log_marker(rec, "ee/goal", position, 0.02, rerun::Color::from_rgb(40, 200, 80), label)
    }

    /// A marker where a motion ended: blue, at `P/ee/reached`.
    pub fn log_reached(&self, rec: &RecordingStream, position: Point3<f64>, label: &str) -> RecordingStreamResult<()> {
        self.log_marker(rec, "ee/reached", position, 0.015, rerun::Color::from_rgb(60, 120, 255), label)
    }

    /// The planning scene's obstacles, each at `P/scene/<name>` with its pose: boxes,
    /// cylinders, spheres and capsules in a translucent orange (a mesh obstacle is named, not
    /// drawn; the floor is the viewer's own grid). Obstacles of `previous` that are gone are
    /// cleared; `previous` becomes this scene's names.
    pub fn log_obstacles(&self, rec: &RecordingStream, scene: &PlanningScene, previous: &mut Vec<String>) -> RecordingStreamResult<()> {
        let color = rerun::Color::from_unmultiplied_rgba(255, 140, 40, 160);
        let names: Vec<String> = scene.objects.iter().filter(|o| o.shape != "half-space").map(|o| o.name.clone()).collect();
        for gone in previous.iter().filter(|n| !names.contains(n)) {
            rec.log(child(&self.root, &format!("scene/{gone}")), &rerun::Clear::recursive())?;
        }
        for o in &scene.objects {
            let entity = child(&self.root, &format!("scene/{}", o.name));
            let Some(pose) = isometry(&o.pose) else { continue };
            let s: Vec<f32> = o.size.iter().map(|v| *v as f32).collect();
            let label = [o.name.clone()];
            match (o.shape.as_str(), s.as_slice()) {
                ("box", &[x, y, z]) => {
                    rec.log(entity.clone(), &rerun::Boxes3D::from_sizes([[x, y, z]]).with_colors([color]).with_labels(label))?
                }
                ("cylinder", &[r, l]) => {
                    rec.log(entity.clone(), &rerun::Cylinders3D::from_lengths_and_radii([l], [r]).with_colors([color]).with_labels(label))?
                }
                ("sphere", &[r]) => {
                    rec.log(entity.clone(), &rerun::Ellipsoids3D::from_radii([r]).with_colors([color]).with_labels(label))?
                }
                ("capsule", &[r, l]) => rec.log(
                    entity.clone(),
                    &rerun::Capsules3D::from_endpoints_and_radii([[0.0, 0.0, -l / 2.0]], [[0.0, 0.0, l / 2.0]], [r])
                        .with_colors([color])
                        .with_labels(label),
                )?,
                _ => continue,
            }
            rec.log(entity, &transform(&pose))?;
        }
        *previous = names;
        Ok(())
    }

    fn log_marker(
        &self,
        rec: &RecordingStream,
        entity: &str,
        p: Point3<f64>,
        radius: f32,
        color: rerun::Color,
        label: &str,
    ) -> RecordingStreamResult<()> {
        let point = [p.x as f32, p.y as f32, p.z as f32];
        rec.log(
            child(&self.root, entity),
            &rerun::Points3D::new([point]).with_radii([radius]).with_colors([color]).with_labels([label.to_string()]),
        )
    }
}

fn log_shape(rec: &RecordingStream, path: &EntityPath, shape: &Shape) -> RecordingStreamResult<()> {
    let color = rgba(shape.color.unwrap_or(DEFAULT_COLOR));
    match &shape.geometry {
        Geometry::Box { size } => rec.log_static(
            path.clone(),
            &rerun::Boxes3D::from_half_sizes([[size[0] as f32 / 2.0, size[1] as f32 / 2.0, size[2] as f32 / 2.0]])
                .with_colors([color])
                .with_fill_mode(rerun::FillMode::Solid),
        ),
        // URDF and rerun cylinders both lie along their local z, centred.
        Geometry::Cylinder { radius, length } => rec.log_static(
            path.clone(),
            &rerun::Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                .with_colors([color])
                .with_fill_mode(rerun::FillMode::Solid),
        ),
        Geometry::Sphere { radius } => rec.log_static(
            path.clone(),
            &rerun::Ellipsoids3D::from_radii([*radius as f32]).with_colors([color]).with_fill_mode(rerun::FillMode::Solid),
        ),
        Geometry::Mesh { mesh, parts, .. } => {
            let vertices: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| [v.x as f32, v.y as f32, v.z as f32]).collect();
            let mut m = rerun::Mesh3D::new(vertices)
                .with_triangle_indices(mesh.triangles.iter().map(|t| rerun::TriangleIndices::from(*t)))
                .with_vertex_normals(vertex_normals(mesh));
            // As RViz draws them: a part's own material wins, the URDF <material> colours the
            // parts without one.
            if parts.iter().any(|p| p.color.is_some()) {
                let mut colors = vec![color; mesh.vertices.len()];
                for part in parts {
                    let c = part.color.map_or(color, |[r, g, b, a]| rgba([r as f64, g as f64, b as f64, a as f64]));
                    for t in &mesh.triangles[part.triangles.clone()] {
                        for &v in t {
                            colors[v as usize] = c;
                        }
                    }
                }
                m = m.with_vertex_colors(colors);
            } else {
                m = m.with_albedo_factor(color.0);
            }
            rec.log_static(path.clone(), &m)
        }
    }
}

/// Area-weighted vertex normals, so that meshes are shaded smoothly.
fn vertex_normals(mesh: &braco_robot::TriMesh) -> Vec<[f32; 3]> {
    let mut n = vec![Vector3::<f64>::zeros(); mesh.vertices.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let face = (b - a).cross(&(c - a));
        for i in t {
            n[*i as usize] += face;
        }
    }
    n.iter()
        .map(|v| {
            let u = v.try_normalize(1e-12).unwrap_or_else(Vector3::z);
            [u.x as f32, u.y as f32, u.z as f32]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn link_entities_nest_as_the_urdf_tree_under_the_namespace() {
        let robot = Arc::new(Robot::load("arm_model").unwrap());
        let scene = Scene::new("lab/alice/arm_model", robot.clone());
        let tip = scene.link_path(robot.end_effector()).to_string();
        assert!(tip.starts_with("/lab/alice/arm_model/robot/"), "{tip}");
        // Every link's entity is its parent's entity plus its name.
        for (id, link) in robot.links.iter().enumerate() {
            let path = scene.link_path(id).to_string();
            assert!(path.ends_with(&link.name), "{path} vs {}", link.name);
            if let Some(p) = scene.parents[id] {
                assert!(path.starts_with(&scene.link_path(p).to_string()), "{path} is not under its parent");
            }
        }
    }

    #[test]
    fn a_pose_with_nan_or_a_zero_quaternion_is_refused() {
        let mut p = Pose::default();
        assert!(isometry(&p).is_some());
        p.position.x = f64::NAN;
        assert!(isometry(&p).is_none());
        let mut zero = Pose::default();
        zero.orientation.w = 0.0;
        assert!(isometry(&zero).is_none());
    }
}
