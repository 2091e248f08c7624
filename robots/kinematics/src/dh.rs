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
//!
//! [`Fk8`] evaluates the standard table for eight joint vectors at once: what the closed-form
//! IK checks its (up to eight) branches with.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::{chain::Chain, lanes::V3, ChainJointKind};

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

/// How a row's `Rx(α)` acts on the frame: not at all, a quarter turn (`sin α` = ±1: a swap of
/// the y and z columns with a sign), or any angle.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Twist {
    None,
    Quarter(f64),
    Any { c: f64, s: f64 },
}

/// A revolute row's θ offset: none, half a turn (both cosine and sine change sign), or any.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Offset {
    None,
    Half,
    Any,
}

/// One standard row, ready for [`Fk8`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row8 {
    kind: ChainJointKind,
    /// cos θ, sin θ of the row's θ: the offset added to a revolute joint's angle, or a
    /// prismatic joint's constant angle.
    theta_cs: (f64, f64),
    /// Revolute: which kind of offset `theta_cs` is.
    offset: Offset,
    /// m (prismatic: the offset added to the joint value).
    d: f64,
    /// m.
    a: f64,
    twist: Twist,
}

/// The lanes [`Fk8`] computes at once: two, in one SSE2 register each. Eight lanes at once
/// (`f64x8`) spill the frame's twelve components out of the sixteen registers and took
/// 1.4 times as long.
type Lane = wide::f64x2;
const WIDTH: usize = 2;

/// Frames, one per lane: the rotation's columns x, y, z and the origin, root frame.
struct Frames {
    x: V3<Lane>,
    y: V3<Lane>,
    z: V3<Lane>,
    p: V3<Lane>,
}

/// The angle in [0, π] whose sine is `sin` ≥ 0 and cosine `cos`. A small one (what a
/// confirmed IK answer has) is `asin`'s Taylor series, `s + s³/6`, whose next term
/// (3 s⁵/40) is below 1e-21 rad for s < 1e-4; others take `atan2`.
#[inline]
fn angle_of(sin: f64, cos: f64) -> f64 {
    if sin < 1e-4 && cos > 0.0 {
        sin + sin * sin * sin / 6.0
    } else {
        sin.atan2(cos)
    }
}

/// The chain's FK for eight joint vectors at once, through its standard DH table
/// (`base · Π Rz(θᵢ) Tz(dᵢ) Tx(aᵢ) Rx(αᵢ) · tool`, which is the chain's FK exactly, see
/// [`standard`]), two lanes of `wide`'s SIMD at a time.
///
/// Each row costs two column turns and one or two column sums per lane, and less where the
/// table has zeros and quarter turns (the UR5's six rows have one offset each and twists of
/// 0 or ±π/2): about a third of the products of composing the URDF's general origins.
/// Offsets below 1e-15 m, twists within 1e-15 of 0 or ±π/2 and θ offsets within 1e-15 of 0
/// or π are taken as exact, which moves the result by less than 1e-14.
#[derive(Debug, Clone)]
pub struct Fk8 {
    base_r: Matrix3<f64>,
    base_p: Vector3<f64>,
    rows: Vec<Row8>,
    tool_r: Matrix3<f64>,
    tool_p: Vector3<f64>,
}

impl Fk8 {
    /// Compiles the chain's standard DH table.
    pub fn new(chain: &Chain) -> Fk8 {
        let table = standard(chain);
        let tiny = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
        let rows = table
            .rows
            .iter()
            .map(|r| {
                let (s, c) = r.alpha.sin_cos();
                let twist = if s.abs() < 1e-15 && c > 0.0 {
                    Twist::None
                } else if c.abs() < 1e-15 {
                    Twist::Quarter(s.signum())
                } else {
                    Twist::Any { c, s }
                };
                let (st, ct) = r.theta.sin_cos();
                let offset = match (st.abs() < 1e-15, ct > 0.0) {
                    (true, true) => Offset::None,
                    (true, false) => Offset::Half,
                    _ => Offset::Any,
                };
                Row8 { kind: r.kind, theta_cs: (ct, st), offset, d: tiny(r.d), a: tiny(r.a), twist }
            })
            .collect();
        Fk8 {
            base_r: table.base.rotation.to_rotation_matrix().into_inner(),
            base_p: table.base.translation.vector,
            rows,
            tool_r: table.tool.rotation.to_rotation_matrix().into_inner(),
            tool_p: table.tool.translation.vector,
        }
    }

    /// The last DH frame of lanes `from .. from + WIDTH`, with `joint(k, from)` giving row
    /// k's lanes: (cos, sin) of a revolute joint's angle, or a prismatic joint's value
    /// (in the first).
    #[inline(always)]
    fn frames(&self, from: usize, mut joint: impl FnMut(usize, usize) -> (Lane, Lane)) -> Frames {
        let splat = Lane::splat;
        let col = |k: usize| V3::splat(&self.base_r.column(k).into_owned());
        let mut f = Frames { x: col(0), y: col(1), z: col(2), p: V3::splat(&self.base_p) };
        for (k, row) in self.rows.iter().enumerate() {
            let (u, v) = joint(k, from);
            let (ct, st) = (splat(row.theta_cs.0), splat(row.theta_cs.1));
            let (c, s, d) = match (row.kind, row.offset) {
                // θ = q + θ₀: (cos, sin) of the sum.
                (ChainJointKind::Revolute, Offset::None) => (u, v, splat(row.d)),
                (ChainJointKind::Revolute, Offset::Half) => (-u, -v, splat(row.d)),
                (ChainJointKind::Revolute, Offset::Any) => (u * ct - v * st, v * ct + u * st, splat(row.d)),
                (ChainJointKind::Prismatic, _) => (ct, st, u + splat(row.d)),
            };
            // · Rz(θ): x ← c x + s y, y ← c y − s x.
            (f.x, f.y) = (f.x.scale(c) + f.y.scale(s), f.y.scale(c) - f.x.scale(s));
            // · Tz(d) Tx(a): p ← p + d z + a x.
            if row.d != 0.0 || row.kind == ChainJointKind::Prismatic {
                f.p = f.p + f.z.scale(d);
            }
            if row.a != 0.0 {
                f.p = f.p + f.x.scale(splat(row.a));
            }
            // · Rx(α): y ← c y + s z, z ← c z − s y.
            match row.twist {
                Twist::None => {}
                // y ← ±z, z ← ∓y: a swap and a change of sign.
                Twist::Quarter(s) if s > 0.0 => (f.y, f.z) = (f.z, -f.y),
                Twist::Quarter(_) => (f.y, f.z) = (-f.z, f.y),
                Twist::Any { c, s } => (f.y, f.z) = (f.y.scale(splat(c)) + f.z.scale(splat(s)), f.z.scale(splat(c)) - f.y.scale(splat(s))),
            }
        }
        f
    }

    /// Row k's lanes from joint values: (cos, sin) of a revolute angle, a prismatic value.
    #[inline(always)]
    fn lanes_of<'a>(&'a self, q: &'a [[f64; 8]]) -> impl FnMut(usize, usize) -> (Lane, Lane) + 'a {
        move |k, from| {
            let v = Lane::from([q[k][from], q[k][from + 1]]);
            match self.rows[k].kind {
                ChainJointKind::Revolute => {
                    let (s, c) = v.sin_cos();
                    (c, s)
                }
                ChainJointKind::Prismatic => (v, Lane::splat(0.0)),
            }
        }
    }

    /// The tip poses of the eight joint vectors (`q[k]`: joint k's value in each lane), as
    /// [`Chain::fk_unchecked`] gives them one by one, within rounding. `q` must have one row
    /// per joint of finite values.
    pub fn poses(&self, q: &[[f64; 8]]) -> [Isometry3<f64>; 8] {
        let mut out = [Isometry3::identity(); 8];
        for from in (0..8).step_by(WIDTH) {
            let f = self.frames(from, self.lanes_of(q));
            for (l, pose) in out[from..from + WIDTH].iter_mut().enumerate() {
                let lane = |c: &V3<Lane>| Vector3::new(c.x.to_array()[l], c.y.to_array()[l], c.z.to_array()[l]);
                let r = Matrix3::from_columns(&[lane(&f.x), lane(&f.y), lane(&f.z)]);
                let p = lane(&f.p) + r * self.tool_p;
                let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r * self.tool_r));
                *pose = Isometry3::from_parts(Translation3::from(p), rotation);
            }
        }
        out
    }

    /// How far each lane's tip is from `target`: (position error in m, rotation error in rad:
    /// the angle of the rotation between them), without building the poses.
    pub fn errors(&self, q: &[[f64; 8]], target: &Isometry3<f64>) -> [(f64, f64); 8] {
        self.errors_with(target, self.lanes_of(q))
    }

    /// [`Fk8::errors`] for a chain of revolute joints whose angles are given by their cosines
    /// and sines (`turns[k][lane]`, each pair of unit norm): what the closed-form IK, which
    /// knows them exactly, checks its candidates with. A prismatic joint's value is read from
    /// the first of the pair.
    pub(crate) fn errors_at(&self, turns: &Turns, target: &Isometry3<f64>) -> [(f64, f64); 8] {
        self.errors_with(target, |k, from| {
            (Lane::from([turns.c[k][from], turns.c[k][from + 1]]), Lane::from([turns.s[k][from], turns.s[k][from + 1]]))
        })
    }

    #[inline(always)]
    fn errors_with(&self, target: &Isometry3<f64>, mut joint: impl FnMut(usize, usize) -> (Lane, Lane)) -> [(f64, f64); 8] {
        let splat = Lane::splat;
        // The last DH frame's rotation the target asks for, G = R_target R_toolᵀ, against the
        // lanes' R: M = Rᵀ G, whose angle is atan2(|vee(M − Mᵀ)| / 2, (tr M − 1) / 2).
        let g = target.rotation.to_rotation_matrix().into_inner() * self.tool_r.transpose();
        let (g0, g1, g2) = (g.column(0).into_owned(), g.column(1).into_owned(), g.column(2).into_owned());
        let (t, goal) = (self.tool_p, target.translation.vector);
        let mut out = [(0.0, 0.0); 8];
        for from in (0..8).step_by(WIDTH) {
            let f = self.frames(from, &mut joint);
            // The tip, p + R t_tool, less the goal.
            let e = (f.p + f.x.scale(splat(t.x)) + f.y.scale(splat(t.y)) + f.z.scale(splat(t.z))).offset(&-goal);
            let position = e.dot(&e).sqrt().to_array();
            let trace = f.x.dot_c(&g0) + f.y.dot_c(&g1) + f.z.dot_c(&g2);
            let vee = V3 { x: f.z.dot_c(&g1) - f.y.dot_c(&g2), y: f.x.dot_c(&g2) - f.z.dot_c(&g0), z: f.y.dot_c(&g0) - f.x.dot_c(&g1) };
            let sin = (vee.dot(&vee).sqrt() * splat(0.5)).to_array();
            let cos = ((trace - splat(1.0)) * splat(0.5)).to_array();
            for l in 0..WIDTH {
                out[from + l] = (position[l], angle_of(sin[l], cos[l]));
            }
        }
        out
    }
}
/// Six joints × eight lanes of cosines and sines: lane k of joint j is candidate k's joint j.
#[derive(Debug, Clone)]
pub(crate) struct Turns {
    pub c: [[f64; 8]; 6],
    pub s: [[f64; 8]; 6],
}
