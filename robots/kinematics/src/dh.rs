//! Denavit–Hartenberg tables extracted from a chain's joint axes (at zero position).
//!
//! The frames follow the usual construction (Spong, Hutchinson & Vidyasagar, *Robot
//! Modeling and Control*, §3.2): `z_{i-1}` on joint `i`'s axis, `x_i` along the common
//! normal of `z_{i-1}` and `z_i` (through their intersection when they meet, from the
//! previous origin when they are parallel). What the table cannot express (where frame 0
//! sits in the root link, and the tip in the last frame) is kept as `base` and `tool`, so
//! `base · Π rows · tool` is the chain's FK exactly.
//!
//! The modified (Craig) table is the same frames read the other way:
//! row `i` = (`α_{i-1}`, `a_{i-1}`, `d_i`, `θ_i`), with `Tx(a_n) Rx(α_n)` moved into `tool`
//! (`Tx` and `Rx` commute).

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::{chain::Chain, ChainJointKind};

/// Standard (distal) or modified (proximal, Craig) convention.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// `T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)`.
    Standard,
    /// `T_i = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)`.
    Modified,
}

/// One row of a DH table. For the modified convention `a` and `alpha` are `a_{i-1}`, `α_{i-1}`.
#[derive(Debug, Clone, PartialEq)]
pub struct DhRow {
    /// The joint.
    pub joint: String,
    /// Revolute (θ varies) or prismatic (d varies).
    pub kind: ChainJointKind,
    /// m.
    pub a: f64,
    /// rad.
    pub alpha: f64,
    /// m; for a prismatic joint, the offset added to its value.
    pub d: f64,
    /// rad; for a revolute joint, the offset added to its value.
    pub theta: f64,
}

/// A DH table with the transforms it cannot express.
#[derive(Debug, Clone)]
pub struct DhTable {
    /// The convention of the rows.
    pub convention: Convention,
    /// One row per joint, root to tip.
    pub rows: Vec<DhRow>,
    /// Frame 0 in the chain's root link frame.
    pub base: Isometry3<f64>,
    /// The tip link frame in the last DH frame.
    pub tool: Isometry3<f64>,
}

fn rz(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t))
}
fn rx(t: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::x_axis(), t))
}
fn tz(d: f64) -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, d)
}
fn tx(a: f64) -> Isometry3<f64> {
    Isometry3::translation(a, 0.0, 0.0)
}

impl DhTable {
    /// The tip pose for joint values `q` (same order and units as the chain).
    pub fn fk(&self, q: &[f64]) -> Isometry3<f64> {
        let t = self.steps(q).last().map_or(self.base, |s| s.running);
        t * self.tool
    }

    /// Joint `i`'s transform for its value `v`: `A_i(v)`, from frame `i-1` to frame `i`.
    pub fn transform(&self, i: usize, v: f64) -> Isometry3<f64> {
        let r = &self.rows[i];
        let (theta, d) = match r.kind {
            ChainJointKind::Revolute => (r.theta + v, r.d),
            ChainJointKind::Prismatic => (r.theta, r.d + v),
        };
        match self.convention {
            Convention::Standard => rz(theta) * tz(d) * tx(r.a) * rx(r.alpha),
            Convention::Modified => rx(r.alpha) * tx(r.a) * rz(theta) * tz(d),
        }
    }

    /// FK step by step, as a student derives it: each joint's `A_i` and the running product
    /// `base · A_1 ⋯ A_i`. The tip is the last running product times `tool`.
    pub fn steps(&self, q: &[f64]) -> Vec<DhStep> {
        let mut running = self.base;
        (0..self.rows.len().min(q.len()))
            .map(|i| {
                let transform = self.transform(i, q[i]);
                running *= transform;
                DhStep { transform, running }
            })
            .collect()
    }
}

/// One joint's step of [`DhTable::steps`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhStep {
    /// `A_i(q_i)`: frame `i-1` to frame `i`.
    pub transform: Isometry3<f64>,
    /// `base · A_1 ⋯ A_i`: frame `i` in the chain's root.
    pub running: Isometry3<f64>,
}

fn frame(o: Point3<f64>, x: Vector3<f64>, z: Vector3<f64>) -> Isometry3<f64> {
    let y = z.cross(&x);
    let r = Rotation3::from_basis_unchecked(&[x, y, z]);
    Isometry3::from_parts(Translation3::from(o.coords), UnitQuaternion::from_rotation_matrix(&r))
}

fn any_perpendicular(z: &Vector3<f64>) -> Vector3<f64> {
    let t = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    (t - z * z.dot(&t)).normalize()
}

/// Extracts the standard DH table of a chain.
pub fn standard(chain: &Chain) -> DhTable {
    const EPS: f64 = 1e-9;
    // Joint axes at zero position, in the root frame.
    let mut t = Isometry3::identity();
    let mut lines = Vec::new();
    for j in chain.joints() {
        t *= j.origin;
        lines.push((Point3::from(t.translation.vector), (t.rotation * j.axis).normalize()));
    }
    let tip = t * *chain.tip_offset();
    let n = lines.len();
    if n == 0 {
        return DhTable { convention: Convention::Standard, rows: vec![], base: Isometry3::identity(), tool: tip };
    }
    // Origins and x axes of frames 0..n (z_i is the axis of joint i+1; z_n = z_{n-1}).
    let z = |i: usize| if i < n { lines[i].1 } else { lines[n - 1].1 };
    let p = |i: usize| if i < n { lines[i].0 } else { Point3::from(tip.translation.vector) };
    let mut o = vec![Point3::origin(); n + 1];
    let mut x = vec![Vector3::zeros(); n + 1];
    // Frame 0 on joint 1's axis, at the foot of the root origin.
    let (p0, z0) = lines[0];
    o[0] = p0 + z0 * (Point3::origin() - p0).dot(&z0);
    for i in 1..=n {
        let (pa, za, pb, zb) = (p(i - 1), z(i - 1), p(i), z(i));
        let cross = za.cross(&zb);
        if i < n && cross.norm() > EPS {
            // Closest points of two non-parallel lines.
            let w = pa - pb;
            let (a, b, c, d, e) = (za.dot(&za), za.dot(&zb), zb.dot(&zb), za.dot(&w), zb.dot(&w));
            let den = a * c - b * b;
            let sa = (b * e - c * d) / den;
            let sb = (a * e - b * d) / den;
            let (ca, cb) = (pa + za * sa, pb + zb * sb);
            o[i] = cb;
            let gap = cb - ca;
            x[i] = if gap.norm() > EPS { gap.normalize() } else { cross.normalize() };
        } else {
            // The last frame sits at the tip, z along the last axis; a frame on an axis
            // parallel to the previous one, straight across from the previous origin.
            o[i] = if i == n { pb } else { pb + zb * (o[i - 1] - pb).dot(&zb) };
            let gap = o[i] - o[i - 1];
            let gap = gap - za * gap.dot(&za);
            x[i] = if gap.norm() > EPS {
                gap.normalize()
            } else if i > 1 {
                x[i - 1]
            } else {
                any_perpendicular(&za)
            };
        }
    }
    x[0] = if x[1].dot(&z(0)).abs() < EPS { x[1] } else { any_perpendicular(&z(0)) };
    let frames: Vec<Isometry3<f64>> = (0..=n).map(|i| frame(o[i], x[i], z(i))).collect();
    let mut rows = Vec::with_capacity(n);
    for i in 1..=n {
        let (zp, xp, xi, zi) = (z(i - 1), x[i - 1], x[i], z(i));
        let dv = o[i] - o[i - 1];
        let j = &chain.joints()[i - 1];
        rows.push(DhRow {
            joint: j.name.clone(),
            kind: j.kind,
            a: dv.dot(&xi),
            alpha: zp.cross(&zi).dot(&xi).atan2(zp.dot(&zi)),
            d: dv.dot(&zp),
            theta: xp.cross(&xi).dot(&zp).atan2(xp.dot(&xi)),
        });
    }
    DhTable { convention: Convention::Standard, rows, base: frames[0], tool: frames[n].inverse() * tip }
}

/// Extracts the modified (Craig) DH table of a chain.
pub fn modified(chain: &Chain) -> DhTable {
    let std = standard(chain);
    let n = std.rows.len();
    let mut rows = Vec::with_capacity(n);
    for i in 0..n {
        let (a, alpha) = if i == 0 { (0.0, 0.0) } else { (std.rows[i - 1].a, std.rows[i - 1].alpha) };
        rows.push(DhRow { a, alpha, ..std.rows[i].clone() });
    }
    let last = std.rows.last().map_or(Isometry3::identity(), |r| tx(r.a) * rx(r.alpha));
    DhTable { convention: Convention::Modified, rows, base: std.base, tool: last * std.tool }
}
