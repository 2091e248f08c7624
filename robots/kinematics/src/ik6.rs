//! Closed-form IK for the two families 6-DOF industrial arms come in, read off the chain's
//! own joint axes (no DH table needed):
//!
//! - **spherical wrist** (Pieper's condition: the last three axes meet in one point, the
//!   wrist centre), with joints 2 and 3 parallel: PUMA, KUKA, ABB, Fanuc and most teaching
//!   arms. The wrist centre fixes joints 1–3 (a position problem), the wrist then turns the
//!   tool into the orientation.
//! - **three parallel axes** (joints 2, 3 and 4 parallel, axes 5 and 6 meeting): the
//!   Universal Robots family (Hawkins, *Analytic Inverse Kinematics for the Universal Robots
//!   UR-5/UR-10 Arms*, 2013, solves the same family in DH terms).
//!
//! Both are written in the product-of-exponentials form with the Paden–Kahan subproblems
//! (Murray, Li & Sastry, *A Mathematical Introduction to Robotic Manipulation*, 1994, §3.3):
//! every joint angle is a rotation that takes one known vector onto another, or a root of
//! `a cos θ + b sin θ = c`. Up to eight branches: shoulder front/back × elbow up/down × wrist
//! flip/noflip. Singular cases are named and solved with the free joint left where it is:
//! the wrist centre on the base axis (`shoulder over the base`: joint 1 free), the wrist
//! aligned (joints 4 and 6 on one line: only their sum counts), the elbow stretched (one
//! elbow solution). Each candidate is checked by FK in [`super::ik::confirm`]; none is given
//! out unchecked.
//!
//! Written here because no maintained Rust crate solves these families from a URDF: `k`
//! (openrr) has only the numerical solver.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::{
    ik::{IkError, Target},
    Chain, ChainJointKind, KinematicsError,
};

/// Which closed form a 6-DOF chain takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// The last three axes meet in a point; joints 2 and 3 parallel.
    SphericalWrist,
    /// Joints 2, 3 and 4 parallel; axes 5 and 6 meet (the UR family).
    ThreeParallel,
}

impl Family {
    /// In words, for `braco robot info` and the IK node's reports.
    pub fn describe(self) -> &'static str {
        match self {
            Family::SphericalWrist => "spherical wrist (Pieper: the last three axes meet in a point)",
            Family::ThreeParallel => "three parallel axes (joints 2-4, the UR family)",
        }
    }
}

/// Lengths below this are zero, m (and unit-vector components, 1).
const EPS: f64 = 1e-9;

/// The branch names, by (back, down, flip) bits.
const BRANCHES: [&str; 8] = [
    "front_up_noflip",
    "front_up_flip",
    "front_down_noflip",
    "front_down_flip",
    "back_up_noflip",
    "back_up_flip",
    "back_down_noflip",
    "back_down_flip",
];

/// One closed-form candidate: joint angles (not yet wrapped or limit-checked), its branch,
/// and the singularity it sits on, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// rad, chain order.
    pub q: [f64; 6],
    /// `front_up_noflip` … `back_down_flip`.
    pub branch: &'static str,
    /// What makes it singular, in words (a joint was left where it was).
    pub singular: Option<&'static str>,
}

/// Closed-form IK for a 6-DOF chain of one of the [`Family`] kinds.
#[derive(Debug, Clone)]
pub struct Closed6 {
    chain: Chain,
    family: Family,
    /// Each joint's axis (unit) and a point on it, in the root frame at q = 0.
    w: [Vector3<f64>; 6],
    r: [Vector3<f64>; 6],
    /// The tip's pose at q = 0, inverted.
    m_inv: Isometry3<f64>,
    /// The point the last joints do not move: the wrist centre (spherical) or where axes 5
    /// and 6 meet (three parallel), at q = 0.
    center: Vector3<f64>,
    /// Joint 1's "forward": from its axis towards the centre, at q = 0 (front/back).
    forward: Vector3<f64>,
}

/// A unit vector perpendicular to the unit `w` (what a turn about `w` is read off).
fn across(w: &Vector3<f64>) -> Vector3<f64> {
    let side = if w.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    (side - w * w.dot(&side)).normalize()
}

/// An angle with its cosine and sine: each joint angle comes out of one `atan2`, and the
/// rotations that follow are built from the cosine and sine the subproblem already had, with
/// no `sin_cos` (the first profile found a fifth of the time there).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Angle {
    /// rad.
    a: f64,
    c: f64,
    s: f64,
}

impl Angle {
    /// From a point (x, y) off the origin: its bearing.
    fn of(x: f64, y: f64) -> Angle {
        // Not `hypot` (a fifth of the candidates' time in glibc): the values here are lengths
        // and dot products of vectors of order 1 m, far from overflow.
        let h = (x * x + y * y).sqrt();
        Angle { a: y.atan2(x), c: x / h, s: y / h }
    }

    /// From an angle (the free joint of a singular pose: the current one).
    fn new(a: f64) -> Angle {
        let (s, c) = a.sin_cos();
        Angle { a, c, s }
    }
}

/// Rotation by `t` about the unit axis `w` (Rodrigues: c I + s [w]× + (1 − c) w wᵀ).
fn rot(w: &Vector3<f64>, t: Angle) -> Matrix3<f64> {
    let k = 1.0 - t.c;
    let (x, y, z) = (w.x, w.y, w.z);
    Matrix3::new(
        t.c + k * x * x,
        k * x * y - t.s * z,
        k * x * z + t.s * y,
        k * x * y + t.s * z,
        t.c + k * y * y,
        k * y * z - t.s * x,
        k * x * z - t.s * y,
        k * y * z + t.s * x,
        t.c + k * z * z,
    )
}

/// `p` turned by `t` about the line through `r` along `w`.
fn turn(w: &Vector3<f64>, r: &Vector3<f64>, t: Angle, p: &Vector3<f64>) -> Vector3<f64> {
    let v = p - r;
    r + v * t.c + w.cross(&v) * t.s + w * (w.dot(&v) * (1.0 - t.c))
}

/// `p` turned back by `t` about the line through `r` along `w`: the inverse of [`turn`].
fn unturn(w: &Vector3<f64>, r: &Vector3<f64>, t: Angle, p: &Vector3<f64>) -> Vector3<f64> {
    turn(w, r, Angle { a: -t.a, c: t.c, s: -t.s }, p)
}

/// Paden–Kahan subproblem 1: the angle about `w` (through the origin) that turns `u` onto
/// `v`; `None` when `u` lies on the axis (any angle does: the joint is free).
fn sp1(w: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Option<Angle> {
    let (up, vp) = (u - w * w.dot(u), v - w * w.dot(v));
    if up.norm_squared() < EPS * EPS || vp.norm_squared() < EPS * EPS {
        return None;
    }
    Some(Angle::of(up.dot(&vp), w.dot(&up.cross(&vp))))
}

/// The roots of `a cos θ + b sin θ = c`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Roots {
    /// No θ: out of reach.
    None,
    /// Every θ (a = b = c = 0): the joint is free.
    Any,
    /// One (a tangent: stretched) or two.
    Some([Angle; 2], usize),
}

impl Roots {
    /// The roots, or the free joint's `current` value, as a list of up to two.
    fn or_free(self, current: f64) -> ([Angle; 2], usize) {
        match self {
            Roots::Some(r, k) => (r, k),
            Roots::Any => ([Angle::new(current); 2], 1),
            Roots::None => ([Angle::new(0.0); 2], 0),
        }
    }
}

fn trig(a: f64, b: f64, c: f64) -> Roots {
    let h = (a * a + b * b).sqrt();
    if h < EPS {
        return if c.abs() < 1e-7 { Roots::Any } else { Roots::None };
    }
    let x = c / h;
    if x.abs() > 1.0 + 1e-9 {
        return Roots::None;
    }
    // θ = φ ± δ, with cos φ = a/h, sin φ = b/h, cos δ = x.
    let x = x.clamp(-1.0, 1.0);
    let (cp, sp, sd) = (a / h, b / h, (1.0 - x * x).sqrt());
    let phi = b.atan2(a);
    let d = x.acos();
    if d < 1e-7 {
        // A tangent: the one root is φ (δ is rounding, up to 1e-8 from an exact 1).
        let tangent = Angle { a: phi, c: cp, s: sp };
        Roots::Some([tangent, tangent], 1)
    } else {
        let plus = Angle { a: phi + d, c: cp * x - sp * sd, s: sp * x + cp * sd };
        Roots::Some([plus, Angle { a: phi - d, c: cp * x + sp * sd, s: sp * x - cp * sd }], 2)
    }
}

/// Rodrigues' coefficients of `n · rot(w, θ) v = A cos θ + B sin θ + C`.
fn coefficients(n: &Vector3<f64>, w: &Vector3<f64>, v: &Vector3<f64>) -> (f64, f64, f64) {
    let (nw, wv) = (n.dot(w), w.dot(v));
    (n.dot(v) - nw * wv, n.dot(&w.cross(v)), nw * wv)
}

/// The point where two lines (`p1` + s·`d1`, `p2` + t·`d2`) meet, if they do (within EPS).
fn meet(p1: &Vector3<f64>, d1: &Vector3<f64>, p2: &Vector3<f64>, d2: &Vector3<f64>) -> Option<Vector3<f64>> {
    let n = d1.cross(d2);
    if n.norm() < EPS {
        return None;
    }
    let dp = p2 - p1;
    if dp.dot(&n).abs() / n.norm() > 1e-7 {
        return None; // skew lines
    }
    let s = dp.cross(d2).dot(&n) / n.norm_squared();
    Some(p1 + d1 * s)
}

fn parallel(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.cross(b).norm() < 1e-9
}

impl Closed6 {
    /// Reads the family off the chain; `NotApplicable` says why it fits neither.
    pub fn new(chain: &Chain) -> Result<Self, IkError> {
        let na = |why: String| Err(IkError::NotApplicable(why));
        if chain.dof() != 6 {
            return na(format!("it needs exactly 6 joints, the chain has {}", chain.dof()));
        }
        if chain.joints().iter().any(|j| j.kind != ChainJointKind::Revolute) {
            return na("all six joints must be revolute".into());
        }
        let (mut w, mut r) = ([Vector3::zeros(); 6], [Vector3::zeros(); 6]);
        let mut t = Isometry3::identity();
        for (k, j) in chain.joints().iter().enumerate() {
            t *= j.origin;
            w[k] = (t.rotation * j.axis).normalize();
            r[k] = t.translation.vector;
        }
        let m = t * *chain.tip_offset();
        let wrist = meet(&r[3], &w[3], &r[4], &w[4]).filter(|c| meet(c, &w[4], &r[5], &w[5]).is_some_and(|d| (d - c).norm() < 1e-7));
        let (family, center) = if let (Some(c), true) = (wrist, parallel(&w[1], &w[2])) {
            (Family::SphericalWrist, c)
        } else if parallel(&w[1], &w[2]) && parallel(&w[1], &w[3]) && !parallel(&w[1], &w[4]) {
            match meet(&r[4], &w[4], &r[5], &w[5]) {
                Some(c) => (Family::ThreeParallel, c),
                None => return na("joints 2-4 are parallel, but axes 5 and 6 do not meet".into()),
            }
        } else {
            return na("neither a spherical wrist with joints 2 and 3 parallel, nor joints 2-4 parallel with axes 5 and 6 meeting".into());
        };
        if parallel(&w[0], &w[1]) {
            return na("joint 1 is parallel to joint 2".into());
        }
        let off = center - r[0];
        let forward = off - w[0] * w[0].dot(&off);
        Ok(Closed6 { chain: chain.clone(), family, w, r, m_inv: m.inverse(), center, forward })
    }

    /// The chain it solves.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Which family it found.
    pub fn family(&self) -> Family {
        self.family
    }

    /// Every closed-form candidate for a full pose, before wrapping, limits and the FK
    /// check; `current` fills joints a singularity leaves free.
    pub fn candidates(&self, target: &Isometry3<f64>, current: &[f64]) -> Result<Vec<Candidate>, IkError> {
        let t = target.translation.vector;
        if !t.iter().all(|v| v.is_finite()) || !target.rotation.coords.iter().all(|v| v.is_finite()) {
            return Err(KinematicsError::NotFinite { joint: "target".into(), value: f64::NAN }.into());
        }
        let (w, r) = (&self.w, &self.r);
        let g = target * self.m_inv; // = E1 … E6
        let gr = g.rotation.to_rotation_matrix().into_inner();
        let p = (g * Point3::from(self.center)).coords; // where the centre must go
                                                        // Joint 1: the parallel joints keep the centre's offset along their axis (n).
        let n = w[1];
        let v = p - r[0];
        let (a, b, c0) = coefficients(&n, &w[0], &v);
        // n·(E1⁻¹ p − r2) = n·(centre − r2), with E1⁻¹ a turn by −q1: sin flips sign.
        let rhs = n.dot(&(self.center - r[1])) - n.dot(&(r[0] - r[1])) - c0;
        let roots = trig(a, -b, rhs);
        if roots == Roots::None {
            return Err(IkError::OutsideWorkspace {
                reason: format!(
                    "the {} at ({:.4}, {:.4}, {:.4}) cannot be brought to the arm's plane: it is closer to the base axis than the arm's lateral offset",
                    self.center_name(),
                    p.x,
                    p.y,
                    p.z
                ),
            });
        }
        let shoulder_singular = roots == Roots::Any;
        let (q1s, k1) = roots.or_free(current[0]);
        let mut out = Vec::with_capacity(8);
        let mut reach = None;
        for &q1 in &q1s[..k1] {
            let r1 = rot(&w[0], q1);
            let back = self.forward.norm() > EPS && (r1 * self.forward).dot(&(p - r[0])) < 0.0;
            // R1ᵀ times the target's rotation (all of E2 … E6's rotation).
            let a1 = r1.transpose() * gr;
            match self.family {
                Family::SphericalWrist => {
                    let p1 = unturn(&w[0], &r[0], q1, &p);
                    let (elbows, ke) = self.elbow(&self.center, &p1, &mut reach);
                    for &(q2, q3, down, stretched) in &elbows[..ke] {
                        let a = (rot(&w[1], q2) * rot(&w[2], q3)).transpose() * a1;
                        let (wrists, kw) = self.wrist(&a, current);
                        for &(q4, q5, q6, flip, aligned) in &wrists[..kw] {
                            let q = [q1.a, q2.a, q3.a, q4.a, q5.a, q6.a];
                            out.push(self.candidate(q, back, down, flip, [shoulder_singular, stretched, aligned]));
                        }
                    }
                }
                Family::ThreeParallel => {
                    // Joint 5: n·(axis 6's direction) changes only with q5.
                    let d = a1 * w[5];
                    let (ca, cb, cc) = coefficients(&n, &w[4], &w[5]);
                    let (q5s, k5) = trig(ca, cb, n.dot(&d) - cc).or_free(current[4]);
                    for &q5 in &q5s[..k5] {
                        let r5 = rot(&w[4], q5);
                        // Joint 6: nᵀ R5 R6 = nᵀ A1, so R6ᵀ (R5ᵀ n) = A1ᵀ n.
                        let (q6, aligned) = match sp1(&w[5], &(a1.transpose() * n), &(r5.transpose() * n)) {
                            Some(q6) => (q6, false),
                            None => (Angle::new(current[5]), true),
                        };
                        let r6 = rot(&w[5], q6);
                        // Joints 2–4 turn about n by their sum (each by its own axis's sign).
                        let rest = a1 * r6.transpose() * r5.transpose();
                        let v = across(&n);
                        let Some(sum) = sp1(&n, &v, &(rest * v)) else { continue };
                        // The point of axis 4 fixed in link 4 lands where joints 1–3 put it:
                        // p4 = G E6⁻¹ E5⁻¹ r4, then turned back by joint 1.
                        let x = unturn(&w[5], &r[5], q6, &unturn(&w[4], &r[4], q5, &r[3]));
                        let p4 = gr * x + g.translation.vector;
                        let p41 = unturn(&w[0], &r[0], q1, &p4);
                        let (elbows, ke) = self.elbow(&r[3], &p41, &mut reach);
                        for &(q2, q3, down, stretched) in &elbows[..ke] {
                            let (s3, s4) = (w[2].dot(&n).signum(), w[3].dot(&n).signum());
                            let q4 = s4 * (sum.a - q2.a * w[1].dot(&n).signum() - s3 * q3.a);
                            let flip = crate::normalize_angle(q5.a) < 0.0;
                            let q = [q1.a, q2.a, q3.a, q4, q5.a, q6.a];
                            out.push(self.candidate(q, back, down, flip, [shoulder_singular, stretched, aligned]));
                        }
                    }
                }
            }
        }
        if out.is_empty() {
            let reason = match reach {
                Some((dist, lo, hi)) => format!(
                    "the {} would be {dist:.4} m from joint 2's axis; the arm reaches from {lo:.4} to {hi:.4} m",
                    self.center_name()
                ),
                None => "no wrist turn gives that orientation".to_string(),
            };
            return Err(IkError::OutsideWorkspace { reason });
        }
        Ok(out)
    }

    fn center_name(&self) -> &'static str {
        match self.family {
            Family::SphericalWrist => "wrist centre",
            Family::ThreeParallel => "point where axes 5 and 6 meet",
        }
    }

    fn candidate(&self, q: [f64; 6], back: bool, down: bool, flip: bool, singular: [bool; 3]) -> Candidate {
        let names = ["shoulder over the base: joint 1 left where it was", "elbow stretched", "wrist aligned: joints 4 and 6 on one line"];
        Candidate {
            q,
            branch: BRANCHES[usize::from(back) * 4 + usize::from(down) * 2 + usize::from(flip)],
            singular: singular.iter().position(|s| *s).map(|k| names[k]),
        }
    }

    /// Joints 2 and 3 that take the point `x` (fixed in link 3 at q = 0) to `target` (in
    /// joint 1's unturned frame): (q2, q3, elbow down, stretched), up to two.
    #[allow(clippy::type_complexity)]
    fn elbow(
        &self,
        x: &Vector3<f64>,
        target: &Vector3<f64>,
        reach: &mut Option<(f64, f64, f64)>,
    ) -> ([(Angle, Angle, bool, bool); 2], usize) {
        let (w, r) = (&self.w, &self.r);
        let perp = |v: Vector3<f64>| v - w[1] * w[1].dot(&v);
        let u = perp(x - r[2]);
        let l = perp(r[2] - r[1]);
        let d = perp(target - r[1]);
        // |l + rot(w3, q3) u|² = |d|²; rot about w3 (±w2) keeps the plane.
        let (a, b) = (l.dot(&u), l.dot(&w[2].cross(&u)));
        let c = 0.5 * (d.norm_squared() - l.norm_squared() - u.norm_squared());
        let none = Angle::new(0.0);
        let mut out = [(none, none, false, false); 2];
        let (roots, k) = match trig(a, b, c) {
            Roots::None => {
                *reach = Some((d.norm(), (l.norm() - u.norm()).abs(), l.norm() + u.norm()));
                return (out, 0);
            }
            roots => roots.or_free(0.0),
        };
        let stretched = k == 1;
        let to = target - r[1];
        let line = to.normalize();
        let mut n = 0;
        for &q3 in &roots[..k] {
            let x3 = turn(&w[2], &r[2], q3, x);
            let Some(q2) = sp1(&w[1], &(x3 - r[1]), &to) else { continue };
            // Down: the elbow is below (against joint 1's axis) the shoulder–target line.
            let elbow = turn(&w[1], &r[1], q2, &r[2]) - r[1];
            let off = elbow - line * line.dot(&elbow);
            out[n] = (q2, q3, off.dot(&w[0]) < 0.0, stretched);
            n += 1;
        }
        (out, n)
    }

    /// The spherical wrist: rot(w4, q4) rot(w5, q5) rot(w6, q6) = `a` (Paden–Kahan 2, then 1):
    /// (q4, q5, q6, flip, aligned), up to two.
    #[allow(clippy::type_complexity)]
    fn wrist(&self, a: &Matrix3<f64>, current: &[f64]) -> ([(Angle, Angle, Angle, bool, bool); 2], usize) {
        let w = &self.w;
        let (w4, w5, w6) = (w[3], w[4], w[5]);
        let none = Angle::new(0.0);
        let mut out = [(none, none, none, false, false); 2];
        // z = rot(w5, q5) w6 = rot(w4, −q4) (a w6): on both cones.
        let (p, q) = (w6, a * w6);
        let c = w4.dot(&w5);
        let den = c * c - 1.0;
        let alpha = (c * w5.dot(&p) - w4.dot(&q)) / den;
        let beta = (c * w4.dot(&q) - w5.dot(&p)) / den;
        let cross = w4.cross(&w5);
        let g2 = (p.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * c) / cross.norm_squared();
        if g2 < -1e-9 {
            return (out, 0);
        }
        let g = g2.max(0.0).sqrt();
        let base = w4 * alpha + w5 * beta;
        let (zs, k) = if g < 1e-9 { ([base, base], 1) } else { ([base + cross * g, base - cross * g], 2) };
        let mut n = 0;
        for z in &zs[..k] {
            let Some(q5) = sp1(&w5, &p, z) else { continue };
            let (q4, aligned) = match sp1(&w4, z, &q) {
                Some(q4) => (q4, false),
                None => (Angle::new(current[3]), true),
            };
            // Joint 6 turns what is left: a vector across its axis.
            let v = across(&w6);
            let left = (rot(&w4, q4) * rot(&w5, q5)).transpose() * (a * v);
            let Some(q6) = sp1(&w6, &v, &left) else { continue };
            out[n] = (q4, q5, q6, crate::normalize_angle(q5.a) < 0.0, aligned || g < 1e-9);
            n += 1;
        }
        (out, n)
    }

    /// Candidates for a target with an orientation, as [`Closed6::candidates`].
    pub fn candidates_for(&self, target: &Target, current: &[f64]) -> Result<Vec<Candidate>, IkError> {
        let rotation = target.orientation.unwrap_or_else(|| self.chain.fk_unchecked(current).rotation);
        self.candidates(&Isometry3::from_parts(target.position.into(), rotation), current)
    }
}
