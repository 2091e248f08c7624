//! Spheres that cover a link's collision geometry: what the planner checks, many at a time.
//!
//! **The bound**: every point of a primitive (box, cylinder, sphere) and every point of a
//! mesh's surface lies inside the union of its spheres, exactly (each sphere is widened by
//! [`SLACK`] against rounding). A mesh's inside is not covered where it is thicker than its
//! spheres; an obstacle can reach it only through the surface, which is covered.
//!
//! How the spheres are made, without a library (none is kept up for Rust; VAMP's and
//! MoveIt's spherizers are offline Python and C++ tools):
//! - a `<sphere>` is itself;
//! - a box is cut into near-cubic cells, as many along each side as it is long against its
//!   shortest side (at most [`MAX_CELLS`] each), each cell inside the sphere through its corners;
//! - a cylinder is cut into slices no longer than its radius, each inside the sphere through
//!   its rim (a flat disc into columns instead);
//! - a mesh's triangles are first cut so that none is longer than the target radius, then split
//!   into groups along the longest side of their box, at the median, until each group's sphere
//!   (the box's centre, through the farthest vertex) is at most the target: the target is 0.6
//!   of the mesh's thinnest width, so a tube gets slices about as long as it is wide. A ball
//!   holds a triangle when it holds its three corners, so the cover is exact.
//!
//! How far the spheres reach out of the geometry is measured by [`overhang`].

use nalgebra::{Point3, Vector3};

use braco_robot::{Geometry, Shape as LinkShape, TriMesh};

/// m: every sphere is this much larger than the points it must hold (rounding).
pub const SLACK: f64 = 1e-9;
/// At most this many cells along a side of a box, or slices of a cylinder.
pub const MAX_CELLS: usize = 6;
/// At most this many spheres for one mesh (the target radius grows until it fits).
pub const MAX_MESH_SPHERES: usize = 32;

/// A sphere in some frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// m.
    pub center: Vector3<f64>,
    /// m.
    pub radius: f64,
}

impl Sphere {
    /// Whether it holds point `p`.
    pub fn holds(&self, p: &Vector3<f64>) -> bool {
        (p - self.center).norm() <= self.radius
    }
}

/// The spheres of one collision shape, in the link's frame.
pub fn cover(shape: &LinkShape) -> Vec<Sphere> {
    let local = match &shape.geometry {
        Geometry::Sphere { radius } => vec![Sphere { center: Vector3::zeros(), radius: *radius }],
        Geometry::Box { size } => cover_box(*size),
        Geometry::Cylinder { radius, length } => cover_cylinder(*radius, *length),
        Geometry::Mesh { mesh, .. } => cover_mesh(mesh),
    };
    local.into_iter().map(|s| Sphere { center: (shape.origin * Point3::from(s.center)).coords, radius: s.radius + SLACK }).collect()
}

/// The spheres of a link: all its collision shapes', the ones inside another dropped.
pub fn cover_link(shapes: &[LinkShape]) -> Vec<Sphere> {
    let all: Vec<Sphere> = shapes.iter().flat_map(cover).collect();
    prune(all)
}

/// Drops every sphere that lies inside another.
fn prune(mut all: Vec<Sphere>) -> Vec<Sphere> {
    all.sort_by(|a, b| b.radius.total_cmp(&a.radius));
    let mut kept: Vec<Sphere> = Vec::with_capacity(all.len());
    for s in all {
        if !kept.iter().any(|k| (k.center - s.center).norm() + s.radius <= k.radius) {
            kept.push(s);
        }
    }
    kept
}

fn cover_box(size: [f64; 3]) -> Vec<Sphere> {
    let shortest = size.iter().copied().fold(f64::INFINITY, f64::min).max(1e-12);
    let n: Vec<usize> = size.iter().map(|&s| ((s / shortest).ceil() as usize).clamp(1, MAX_CELLS)).collect();
    let cell = Vector3::new(size[0] / n[0] as f64, size[1] / n[1] as f64, size[2] / n[2] as f64);
    let radius = cell.norm() / 2.0;
    let mut out = Vec::with_capacity(n[0] * n[1] * n[2]);
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let c = Vector3::new(
                    -size[0] / 2.0 + (i as f64 + 0.5) * cell.x,
                    -size[1] / 2.0 + (j as f64 + 0.5) * cell.y,
                    -size[2] / 2.0 + (k as f64 + 0.5) * cell.z,
                );
                out.push(Sphere { center: c, radius });
            }
        }
    }
    out
}

fn cover_cylinder(radius: f64, length: f64) -> Vec<Sphere> {
    if length >= radius {
        let n = ((length / radius).ceil() as usize).clamp(1, MAX_CELLS);
        let half = length / (2.0 * n as f64);
        let r = (radius * radius + half * half).sqrt();
        return (0..n).map(|i| Sphere { center: Vector3::new(0.0, 0.0, -length / 2.0 + (2 * i + 1) as f64 * half), radius: r }).collect();
    }
    // A disc: square columns of the disc's thickness (at least a quarter of its radius) that
    // touch the disc, each inside the sphere through its corners.
    let side = length.max(radius / 4.0);
    let n = (2.0 * radius / side).ceil() as i64;
    let r = (side * side / 2.0 + length * length / 4.0).sqrt();
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (-radius + (i as f64 + 0.5) * side, -radius + (j as f64 + 0.5) * side);
            // The column touches the disc when its nearest point to the axis is inside.
            let (nx, ny) = ((x.abs() - side / 2.0).max(0.0), (y.abs() - side / 2.0).max(0.0));
            if nx * nx + ny * ny <= radius * radius {
                out.push(Sphere { center: Vector3::new(x, y, 0.0), radius: r });
            }
        }
    }
    out
}

type Tri = [Vector3<f64>; 3];

fn cover_mesh(mesh: &TriMesh) -> Vec<Sphere> {
    let tris: Vec<Tri> = mesh.triangles.iter().map(|t| t.map(|i| mesh.vertices[i as usize].coords)).collect();
    if tris.is_empty() {
        return Vec::new();
    }
    let mut target = 0.6 * thinnest_width(&mesh.vertices).max(0.005);
    loop {
        let spheres = cluster(&subdivide(&tris, target), target);
        if spheres.len() <= MAX_MESH_SPHERES {
            return spheres;
        }
        target *= 1.25;
    }
}

/// The mesh's smallest extent across its principal axes, m.
fn thinnest_width(points: &[Point3<f64>]) -> f64 {
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let cov = points.iter().fold(nalgebra::Matrix3::zeros(), |a, p| {
        let d = p.coords - mean;
        a + d * d.transpose()
    }) / n;
    let axes = nalgebra::SymmetricEigen::new(cov).eigenvectors;
    (0..3)
        .map(|k| {
            let axis = axes.column(k);
            let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let x = p.coords.dot(&axis);
                (lo.min(x), hi.max(x))
            });
            hi - lo
        })
        .fold(f64::INFINITY, f64::min)
}

/// Cuts every triangle at the middle of its longest edge until no edge is longer than `max`.
fn subdivide(tris: &[Tri], max: f64) -> Vec<Tri> {
    let mut out = Vec::with_capacity(tris.len());
    let mut stack: Vec<Tri> = tris.to_vec();
    while let Some(t) = stack.pop() {
        let edges = [(t[1] - t[0]).norm(), (t[2] - t[1]).norm(), (t[0] - t[2]).norm()];
        let (k, longest) = edges.iter().copied().enumerate().fold((0, 0.0), |b, (i, e)| if e > b.1 { (i, e) } else { b });
        if longest <= max {
            out.push(t);
            continue;
        }
        let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        let m = (a + b) / 2.0;
        stack.push([a, m, c]);
        stack.push([m, b, c]);
    }
    out
}

/// The ball around a set of points: the centre of their box, through the farthest one.
fn ball<'a>(points: impl Iterator<Item = &'a Vector3<f64>> + Clone) -> Sphere {
    let (lo, hi) =
        points.clone().fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
    let center = (lo + hi) / 2.0;
    let radius = points.map(|p| (p - center).norm()).fold(0.0, f64::max);
    Sphere { center, radius }
}

fn cluster(tris: &[Tri], target: f64) -> Vec<Sphere> {
    let mut out = Vec::new();
    let mut stack: Vec<Vec<Tri>> = vec![tris.to_vec()];
    while let Some(group) = stack.pop() {
        let s = ball(group.iter().flatten());
        if s.radius <= target || group.len() == 1 {
            out.push(s);
            continue;
        }
        let (lo, hi) = group
            .iter()
            .flatten()
            .fold((Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        let axis = (hi - lo).imax();
        let mut keyed: Vec<(f64, Tri)> = group.into_iter().map(|t| ((t[0][axis] + t[1][axis] + t[2][axis]) / 3.0, t)).collect();
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        let right = keyed.split_off(keyed.len() / 2);
        stack.push(keyed.into_iter().map(|(_, t)| t).collect());
        stack.push(right.into_iter().map(|(_, t)| t).collect());
    }
    out
}

/// How far a link's spheres reach out of its geometry, m: the largest distance from a point
/// on a sphere's surface (one not inside another sphere of the link) to the nearest point of
/// the geometry, over `samples` points per sphere. 0 for a link of spheres only.
pub fn overhang(shapes: &[LinkShape], spheres: &[Sphere], samples: usize) -> f64 {
    let exact = crate::geometry::LinkGeometry::new(shapes);
    let mut worst: f64 = 0.0;
    for (i, s) in spheres.iter().enumerate() {
        for p in fibonacci(samples) {
            let x = s.center + p * s.radius;
            let covered_elsewhere = spheres.iter().enumerate().any(|(j, o)| j != i && (x - o.center).norm() < o.radius - 1e-12);
            if !covered_elsewhere {
                worst = worst.max(exact.distance_to(&x));
            }
        }
    }
    worst
}

/// `n` unit vectors spread evenly on the sphere (a Fibonacci lattice).
fn fibonacci(n: usize) -> impl Iterator<Item = Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n).map(move |i| {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).sqrt();
        let a = golden * i as f64;
        Vector3::new(r * a.cos(), r * a.sin(), z)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    fn shape(geometry: Geometry) -> LinkShape {
        LinkShape { origin: Isometry3::translation(0.1, -0.2, 0.3), geometry, color: None }
    }

    /// Points on and in the geometry, in the link frame.
    fn points_of(s: &LinkShape) -> Vec<Vector3<f64>> {
        let mut local = Vec::new();
        match &s.geometry {
            Geometry::Box { size } => {
                for i in 0..=10 {
                    for j in 0..=10 {
                        for k in 0..=10 {
                            local.push(Vector3::new(
                                size[0] * (i as f64 / 10.0 - 0.5),
                                size[1] * (j as f64 / 10.0 - 0.5),
                                size[2] * (k as f64 / 10.0 - 0.5),
                            ));
                        }
                    }
                }
            }
            Geometry::Cylinder { radius, length } => {
                for i in 0..=10 {
                    for a in 0..24 {
                        for r in 0..=4 {
                            let (rr, t) = (radius * r as f64 / 4.0, a as f64 / 24.0 * std::f64::consts::TAU);
                            local.push(Vector3::new(rr * t.cos(), rr * t.sin(), length * (i as f64 / 10.0 - 0.5)));
                        }
                    }
                }
            }
            Geometry::Mesh { mesh, .. } => {
                for t in &mesh.triangles {
                    let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
                    for (u, v) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.3, 0.3), (0.5, 0.5), (0.1, 0.8)] {
                        local.push(a + (b - a) * u + (c - a) * v);
                    }
                }
            }
            Geometry::Sphere { .. } => {}
        }
        local.into_iter().map(|p| (s.origin * Point3::from(p)).coords).collect()
    }

    fn assert_covered(s: &LinkShape) {
        let spheres = cover_link(std::slice::from_ref(s));
        for p in points_of(s) {
            assert!(spheres.iter().any(|b| b.holds(&p)), "{p:?} of a {:?} is in no sphere", s.geometry);
        }
    }

    #[test]
    fn every_point_of_a_box_a_cylinder_a_disc_and_a_mesh_is_inside_the_spheres() {
        assert_covered(&shape(Geometry::Box { size: [0.4, 0.05, 0.1] }));
        assert_covered(&shape(Geometry::Box { size: [0.1, 0.1, 0.1] }));
        assert_covered(&shape(Geometry::Cylinder { radius: 0.05, length: 0.4 }));
        assert_covered(&shape(Geometry::Cylinder { radius: 0.2, length: 0.02 }));
        let mesh = TriMesh::cylinder(0.05, 0.3, 16);
        let geometry = Geometry::Mesh {
            uri: "test".into(),
            path: "test.stl".into(),
            scale: [1.0; 3],
            mesh: std::sync::Arc::new(mesh),
            parts: vec![],
            format: braco_robot::MeshFormat::Stl,
        };
        assert_covered(&shape(geometry));
    }

    #[test]
    fn a_long_box_gets_spheres_about_its_width_and_a_small_overhang() {
        let s = shape(Geometry::Box { size: [0.5, 0.1, 0.1] });
        let spheres = cover_link(std::slice::from_ref(&s));
        assert_eq!(spheres.len(), 5);
        let over = overhang(std::slice::from_ref(&s), &spheres, 200);
        // A cube cell of side 0.1 in the sphere through its corners reaches 0.0366 m past a
        // face; the union of five reaches less.
        assert!(over > 0.005 && over < 0.037, "overhang {over}");
    }
}
