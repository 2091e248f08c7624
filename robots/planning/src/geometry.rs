//! The parry side: braco's shapes and poses as parry's, a link's geometry placed, and whether
//! two sets of shapes are nearer than a margin. What the checker confirms a contact of the
//! spheres on, and what the exact check uses.

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::{
    math::{Pose, Rot3, Vector as PVector},
    shape::{SharedShape, TriMeshFlags},
};

use braco_robot::{Geometry, Shape as LinkShape, TriMesh};

use crate::scene::Shape;

/// nalgebra to parry (glam) pose.
pub(crate) fn pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.into_inner();
    Pose::from_parts(PVector::new(t.x, t.y, t.z), Rot3::from_xyzw(q.i, q.j, q.k, q.w))
}

/// nalgebra to parry (glam) vector.
pub(crate) fn vector(v: &Vector3<f64>) -> PVector {
    PVector::new(v.x, v.y, v.z)
}

/// A braco mesh as parry's, with what its inside test needs (oriented, merged vertices).
pub(crate) fn trimesh(mesh: &TriMesh) -> parry3d_f64::shape::TriMesh {
    let vertices = mesh.vertices.iter().map(|p| vector(&p.coords)).collect();
    let flags = TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES;
    parry3d_f64::shape::TriMesh::with_flags(vertices, mesh.triangles.clone(), flags)
        .or_else(|_| parry3d_f64::shape::TriMesh::new(mesh.vertices.iter().map(|p| vector(&p.coords)).collect(), mesh.triangles.clone()))
        .expect("a loaded mesh has triangles")
}

/// URDF cylinders are along z, parry's along y: a quarter turn about x.
fn z_to_y() -> Isometry3<f64> {
    Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
}

/// A link's collision shapes as parry shapes, each with its pose in the link frame.
#[derive(Debug, Clone)]
pub(crate) struct LinkGeometry {
    parts: Vec<(Isometry3<f64>, SharedShape)>,
}

impl LinkGeometry {
    /// The shapes as they are: meshes as triangle meshes (the exact check).
    pub(crate) fn new(shapes: &[LinkShape]) -> LinkGeometry {
        LinkGeometry::build(shapes, false)
    }

    /// The shapes with each mesh as its convex hull: what confirms a contact of the spheres
    /// while planning. A hull holds its mesh, so it errs on the safe side, and GJK on it takes
    /// microseconds where a mesh against a mesh can take milliseconds.
    pub(crate) fn hulls(shapes: &[LinkShape]) -> LinkGeometry {
        LinkGeometry::build(shapes, true)
    }

    fn build(shapes: &[LinkShape], hulls: bool) -> LinkGeometry {
        let parts = shapes
            .iter()
            .map(|s| match &s.geometry {
                Geometry::Box { size } => (s.origin, SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)),
                Geometry::Sphere { radius } => (s.origin, SharedShape::ball(*radius)),
                Geometry::Cylinder { radius, length } => (s.origin * z_to_y(), SharedShape::cylinder(length / 2.0, *radius)),
                Geometry::Mesh { mesh, .. } if hulls => {
                    let points: Vec<PVector> = mesh.vertices.iter().map(|p| vector(&p.coords)).collect();
                    (s.origin, SharedShape::convex_hull(&points).unwrap_or_else(|| SharedShape::new(trimesh(mesh))))
                }
                Geometry::Mesh { mesh, .. } => (s.origin, SharedShape::new(trimesh(mesh))),
            })
            .collect();
        LinkGeometry { parts }
    }

    /// Distance from a point (link frame) to the solid geometry, m; 0 inside.
    pub(crate) fn distance_to(&self, p: &Vector3<f64>) -> f64 {
        self.parts.iter().map(|(at, shape)| shape.distance_to_point(&pose(at), vector(p), true)).fold(f64::INFINITY, f64::min)
    }

    /// The parts placed with the link at `link` (root frame).
    pub(crate) fn placed(&self, link: &Isometry3<f64>) -> Vec<(Pose, &SharedShape)> {
        self.parts.iter().map(|(at, s)| (pose(&(link * at)), s)).collect()
    }

    /// Whether this link at `a` and `other` at `b` are nearer than `margin` (m); touching when
    /// `margin` is 0.
    pub(crate) fn near(&self, a: &Isometry3<f64>, other: &[(Pose, &SharedShape)], margin: f64) -> bool {
        let mine = self.placed(a);
        near(&mine, other, margin)
    }
}

/// Whether two sets of placed parts are nearer than `margin` (m), or touch when it is 0 (an
/// unsupported pair counts as near: the check stays on the safe side).
pub(crate) fn near(a: &[(Pose, &SharedShape)], b: &[(Pose, &SharedShape)], margin: f64) -> bool {
    a.iter().any(|(pa, sa)| {
        b.iter().any(|(pb, sb)| {
            // Two solids (hulls, primitives) are tested as solids; only a mesh's surface can
            // miss a solid it holds.
            let surface = sa.as_trimesh().is_some() || sb.as_trimesh().is_some();
            if margin <= 0.0 {
                parry3d_f64::query::intersection_test(pa, sa.as_ref(), pb, sb.as_ref()).map(|r| r.intersecting).unwrap_or(true)
                    || (surface && inside(pa, sa, pb, sb))
            } else {
                parry3d_f64::query::distance(pa, sa.as_ref(), pb, sb.as_ref()).map(|r| r.distance < margin).unwrap_or(true)
                    || (surface && inside(pa, sa, pb, sb))
            }
        })
    })
}

pub(crate) fn scene_shape(shape: &Shape) -> (Isometry3<f64>, SharedShape) {
    match shape {
        Shape::Box { size } => (Isometry3::identity(), SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)),
        Shape::Cylinder { radius, length } => (z_to_y(), SharedShape::cylinder(length / 2.0, *radius)),
        Shape::Sphere { radius } => (Isometry3::identity(), SharedShape::ball(*radius)),
        Shape::Capsule { radius, length } => (Isometry3::identity(), SharedShape::capsule_z(length / 2.0, *radius)),
        Shape::Mesh { mesh, .. } => (Isometry3::identity(), SharedShape::new(trimesh(mesh))),
        Shape::HalfSpace => (Isometry3::identity(), SharedShape::halfspace(PVector::new(0.0, 0.0, 1.0))),
    }
}

/// A mesh's surfaces can miss each other while one solid holds the other: test one point of
/// each inside the other (a primitive's centre, a mesh's first vertex).
fn inside(pa: &Pose, sa: &SharedShape, pb: &Pose, sb: &SharedShape) -> bool {
    let some_point = |p: &Pose, s: &SharedShape| -> PVector {
        match s.as_trimesh() {
            Some(m) => p.transform_point(m.vertices()[0]),
            None => p.translation,
        }
    };
    let holds =
        |p: &Pose, s: &SharedShape, x: PVector| s.as_trimesh().is_none_or(|m| m.pseudo_normals().is_some()) && s.contains_point(p, x);
    holds(pa, sa, some_point(pb, sb)) || holds(pb, sb, some_point(pa, sa))
}
