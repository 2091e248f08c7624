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

use nalgebra::{Isometry3, Rotation3, Unit, UnitQuaternion, Vector3};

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

/// Rotation by `angle` about the unit axis `w`.
fn rot(w: &Vector3<f64>, angle: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Unit::new_unchecked(*w), angle)
}

/// `p` turned by `angle` about the line through `r` along `w`.
fn turn(w: &Vector3<f64>, r: &Vector3<f64>, angle: f64, p: &Vector3<f64>) -> Vector3<f64> {
    r + rot(w, angle) * (p - r)
}

/// The screw motion of a revolute joint, rotation `q` about the line through `r`.
fn screw(q: UnitQuaternion<f64>, r: &Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts((r - q * r).into(), q)
}

/// Paden–Kahan subproblem 1: the angle about `w` (through the origin) that turns `u` onto
/// `v`; `None` when `u` lies on the axis (any angle does: the joint is free).
fn sp1(w: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Option<f64> {
    let (up, vp) = (u - w * w.dot(u), v - w * w.dot(v));
    if up.norm() < EPS || vp.norm() < EPS {
        return None;
    }
    Some(w.dot(&up.cross(&vp)).atan2(up.dot(&vp)))
}

/// The roots of `a cos θ + b sin θ = c`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Roots {
    /// No θ: out of reach.
    None,
    /// Every θ (a = b = c = 0): the joint is free.
    Any,
    /// One (a tangent: stretched) or two.
    Some([f64; 2], usize),
}

fn trig(a: f64, b: f64, c: f64) -> Roots {
    let h = a.hypot(b);
    if h < EPS {
        return if c.abs() < 1e-7 { Roots::Any } else { Roots::None };
    }
    let x = c / h;
    if x.abs() > 1.0 + 1e-9 {
        return Roots::None;
    }
    let phi = b.atan2(a);
    let d = x.clamp(-1.0, 1.0).acos();
    if d < 1e-7 {
        Roots::Some([phi, phi], 1)
    } else {
        Roots::Some([phi + d, phi - d], 2)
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
        let p = g * nalgebra::Point3::from(self.center); // where the centre must go
        let p = p.coords;
        // Joint 1: the parallel joints keep the centre's offset along their axis (n).
        let n = w[1];
        let v = p - r[0];
        let (a, b, c0) = coefficients(&n, &w[0], &v);
        // n·(E1⁻¹ p − r2) = n·(centre − r2), with E1⁻¹ a turn by −q1: sin flips sign.
        let rhs = n.dot(&(self.center - r[1])) - n.dot(&(r[0] - r[1])) - c0;
        let mut shoulder_singular = false;
        let q1s: Vec<f64> = match trig(a, -b, rhs) {
            Roots::None => {
                return Err(IkError::OutsideWorkspace {
                    reason: format!(
                        "the {} at ({:.4}, {:.4}, {:.4}) cannot be brought to the arm's plane: it is closer to the base axis than the arm's lateral offset",
                        self.center_name(),
                        p.x,
                        p.y,
                        p.z
                    ),
                })
            }
            Roots::Any => {
                shoulder_singular = true;
                vec![current[0]]
            }
            Roots::Some(q, k) => q[..k].to_vec(),
        };
        let mut out = Vec::with_capacity(8);
        let mut reach = None;
        for q1 in q1s {
            let r1 = rot(&w[0], q1);
            let e1 = screw(UnitQuaternion::from_rotation_matrix(&r1), &r[0]);
            let back = self.forward.norm() > EPS && (r1 * self.forward).dot(&(p - r[0])) < 0.0;
            match self.family {
                Family::SphericalWrist => {
                    let p1 = e1.inverse() * nalgebra::Point3::from(p);
                    for (q2, q3, down, stretched) in self.elbow(&self.center, &p1.coords, &mut reach) {
                        let r03 = r1 * rot(&w[1], q2) * rot(&w[2], q3);
                        let a = r03.inverse() * g.rotation.to_rotation_matrix();
                        for (q4, q5, q6, flip, aligned) in self.wrist(&a, current) {
                            out.push(self.candidate([q1, q2, q3, q4, q5, q6], back, down, flip, [shoulder_singular, stretched, aligned]));
                        }
                    }
                }
                Family::ThreeParallel => {
                    // Joint 5: n·(axis 6's direction) changes only with q5.
                    let a1 = r1.inverse() * g.rotation.to_rotation_matrix();
                    let d = a1 * w[5];
                    let (ca, cb, cc) = coefficients(&n, &w[4], &w[5]);
                    let q5s: Vec<f64> = match trig(ca, cb, n.dot(&d) - cc) {
                        Roots::None => continue,
                        Roots::Any => vec![current[4]],
                        Roots::Some(q, k) => q[..k].to_vec(),
                    };
                    for q5 in q5s {
                        let r5 = rot(&w[4], q5);
                        // Joint 6: nᵀ R5 R6 = nᵀ A1, so R6ᵀ (R5ᵀ n) = A1ᵀ n.
                        let (q6, aligned) = match sp1(&w[5], &(a1.inverse() * n), &(r5.inverse() * n)) {
                            Some(q6) => (q6, false),
                            None => (current[5], true),
                        };
                        let r6 = rot(&w[5], q6);
                        let q5r = UnitQuaternion::from_rotation_matrix(&r5);
                        let q6r = UnitQuaternion::from_rotation_matrix(&r6);
                        // Joints 2–4 turn about n by their sum (each by its own axis's sign).
                        let rest = a1 * r6.inverse() * r5.inverse();
                        let side = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
                        let v = (side - n * n.dot(&side)).normalize();
                        let Some(sum) = sp1(&n, &v, &(rest * v)) else { continue };
                        // The point of axis 4 fixed in link 4 lands where joints 1–3 put it.
                        let e56 = screw(q5r, &r[4]) * screw(q6r, &r[5]);
                        let p4 = g * e56.inverse() * nalgebra::Point3::from(r[3]);
                        let p41 = e1.inverse() * p4;
                        for (q2, q3, down, stretched) in self.elbow(&r[3], &p41.coords, &mut reach) {
                            let (s3, s4) = (w[2].dot(&n).signum(), w[3].dot(&n).signum());
                            let q4 = s4 * (sum - q2 * w[1].dot(&n).signum() - s3 * q3);
                            let flip = crate::normalize_angle(q5) < 0.0;
                            out.push(self.candidate([q1, q2, q3, q4, q5, q6], back, down, flip, [shoulder_singular, stretched, aligned]));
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
    fn elbow(&self, x: &Vector3<f64>, target: &Vector3<f64>, reach: &mut Option<(f64, f64, f64)>) -> Vec<(f64, f64, bool, bool)> {
        let (w, r) = (&self.w, &self.r);
        let perp = |v: Vector3<f64>| v - w[1] * w[1].dot(&v);
        let u = perp(x - r[2]);
        let l = perp(r[2] - r[1]);
        let d = perp(target - r[1]);
        // |l + rot(w3, q3) u|² = |d|²; rot about w3 (±w2) keeps the plane.
        let (a, b) = (l.dot(&u), l.dot(&w[2].cross(&u)));
        let c = 0.5 * (d.norm_squared() - l.norm_squared() - u.norm_squared());
        let roots = match trig(a, b, c) {
            Roots::Some(q, k) => q[..k].to_vec(),
            Roots::Any => vec![0.0],
            Roots::None => {
                *reach = Some((d.norm(), (l.norm() - u.norm()).abs(), l.norm() + u.norm()));
                return Vec::new();
            }
        };
        let stretched = roots.len() == 1;
        let mut out = Vec::new();
        for q3 in roots {
            let x3 = turn(&w[2], &r[2], q3, x);
            let Some(q2) = sp1(&w[1], &(x3 - r[1]), &(target - r[1])) else { continue };
            // Down: the elbow is below (against joint 1's axis) the shoulder–target line.
            let elbow = turn(&w[1], &r[1], q2, &r[2]) - r[1];
            let line = (target - r[1]).normalize();
            let off = elbow - line * line.dot(&elbow);
            out.push((q2, q3, off.dot(&w[0]) < 0.0, stretched));
        }
        out
    }

    /// The spherical wrist: rot(w4, q4) rot(w5, q5) rot(w6, q6) = `a` (Paden–Kahan 2, then 1):
    /// (q4, q5, q6, flip, aligned), up to two.
    fn wrist(&self, a: &Rotation3<f64>, current: &[f64]) -> Vec<(f64, f64, f64, bool, bool)> {
        let w = &self.w;
        let (w4, w5, w6) = (w[3], w[4], w[5]);
        // z = rot(w5, q5) w6 = rot(w4, −q4) (a w6): on both cones.
        let (p, q) = (w6, a * w6);
        let c = w4.dot(&w5);
        let den = c * c - 1.0;
        let alpha = (c * w5.dot(&p) - w4.dot(&q)) / den;
        let beta = (c * w4.dot(&q) - w5.dot(&p)) / den;
        let cross = w4.cross(&w5);
        let g2 = (p.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * c) / cross.norm_squared();
        if g2 < -1e-9 {
            return Vec::new();
        }
        let g = g2.max(0.0).sqrt();
        let zs: Vec<Vector3<f64>> = if g < 1e-9 {
            vec![w4 * alpha + w5 * beta]
        } else {
            vec![w4 * alpha + w5 * beta + cross * g, w4 * alpha + w5 * beta - cross * g]
        };
        let mut out = Vec::new();
        for z in zs {
            let Some(q5) = sp1(&w5, &p, &z) else { continue };
            let (q4, aligned) = match sp1(&w4, &z, &q) {
                Some(q4) => (q4, false),
                None => (current[3], true),
            };
            // Joint 6 turns what is left: a vector across its axis.
            let side = if w6.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            let v = (side - w6 * w6.dot(&side)).normalize();
            let left = rot(&w5, q5).inverse() * rot(&w4, q4).inverse() * a * v;
            let Some(q6) = sp1(&w6, &v, &left) else { continue };
            out.push((q4, q5, q6, crate::normalize_angle(q5) < 0.0, aligned || g < 1e-9));
        }
        out
    }

    /// Candidates for a target with an orientation, as [`Closed6::candidates`].
    pub fn candidates_for(&self, target: &Target, current: &[f64]) -> Result<Vec<Candidate>, IkError> {
        let rotation = target.orientation.unwrap_or_else(|| self.chain.fk_unchecked(current).rotation);
        self.candidates(&Isometry3::from_parts(target.position.into(), rotation), current)
    }
}
