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
//! aligned (joints 4 and 6 on one line: only their sum counts), the elbow stretched or
//! folded (one elbow solution). [`Closed6::solve`] wraps every candidate nearest the current
//! joints and checks it by FK ([`crate::dh::Fk8`], eight at a time); none is given out
//! unchecked.
//!
//! Branch names: `front`/`back` is which of joint 1's two roots (the arm's forward
//! direction, read across its lateral offset, turned toward or away from the target),
//! `up`/`down` which of the elbow's (which side of the shoulder–target line the elbow is, in
//! the plane across joint 2's axis), `noflip`/`flip` which of joint 5's (turned the positive
//! or the negative way from the aligned wrist, where axis 6 lies along axis 4): each of the
//! eight answers of a pose has its own name.
//!
//! Speed: each angle is carried as its cosine and sine (a unit complex number) through the
//! subproblems, so that they need square roots and no trigonometric function; the angles
//! themselves come out at the end, eight `atan2` at a time. The branches are worked out
//! together, in SIMD lanes (the crate's `lanes` module): each family's structure is fixed
//! (two shoulders × two wrists × two elbows for the UR family, two shoulders × two elbows ×
//! two wrists for the spherical wrist), so that each stage is one pass over its lanes: four,
//! then eight. See docs/benchmarks.md for the time against the numerical solver and a peer
//! closed form.
//!
//! Written here because no maintained Rust crate solves these families from a URDF's axes:
//! `k` (openrr) has only the numerical solver, and `rs-opw-kinematics` (the tests' and
//! benches' peer) solves spherical-wrist arms of the OPW layout from seven lengths, not the
//! UR family nor arbitrary axis directions.

use arrayvec::ArrayVec;
use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::{
    dh::{Fk8, Turns},
    lanes::{join, Fixed, Lane, Turn, V3},
    solution::{self as ik, IkError, Solution, Tolerance},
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
    /// rad in (−π, π], chain order.
    pub q: [f64; 6],
    /// `front_up_noflip` … `back_down_flip`.
    pub branch: &'static str,
    /// What makes it singular, in words (a joint was left where it was).
    pub singular: Option<&'static str>,
}

/// The candidates of one pose: at most eight.
pub type Candidates = ArrayVec<Candidate, 8>;

/// What makes a candidate singular (the first that applies is named).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Singular {
    Shoulder,
    Elbow(Fold),
    Wrist,
}

impl Singular {
    fn describe(self) -> &'static str {
        match self {
            Singular::Shoulder => "shoulder over the base: joint 1 left where it was",
            Singular::Elbow(Fold::Stretched) => "elbow stretched",
            Singular::Elbow(Fold::Folded) => "elbow folded back",
            Singular::Wrist => "wrist aligned: joints 4 and 6 on one line",
        }
    }
}

/// A one-root elbow: straight out or folded onto itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fold {
    Stretched,
    Folded,
}

/// An angle by its cosine and sine (a unit complex number): the subproblems turn vectors by
/// it and multiply it without ever needing the angle, which [`Closed6::candidates`] reads off
/// at the end, eight at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Angle {
    c: f64,
    s: f64,
}

impl Angle {
    /// The bearing of the point (x, y) off the origin.
    #[inline]
    fn of(x: f64, y: f64) -> Angle {
        // Not `hypot` (a fifth of the candidates' time in glibc, the first profile found):
        // the values here are lengths and dot products of vectors of order 1 m, far from
        // overflow.
        let k = 1.0 / (x * x + y * y).sqrt();
        Angle { c: x * k, s: y * k }
    }

    /// From an angle, rad (the free joint of a singular pose: the current one).
    fn new(a: f64) -> Angle {
        let (s, c) = a.sin_cos();
        Angle { c, s }
    }

    /// The opposite angle.
    #[inline]
    fn inv(self) -> Angle {
        Angle { c: self.c, s: -self.s }
    }
}

/// The direction `v` turned by `t` about the unit axis `w` (Rodrigues on a vector).
#[inline]
fn spin(w: &Vector3<f64>, t: Angle, v: &Vector3<f64>) -> Vector3<f64> {
    v * t.c + w.cross(v) * t.s + w * (w.dot(v) * (1.0 - t.c))
}

/// The point `p` turned by `t` about the line through `r` along `w`.
#[inline]
fn turn(w: &Vector3<f64>, r: &Vector3<f64>, t: Angle, p: &Vector3<f64>) -> Vector3<f64> {
    r + spin(w, t, &(p - r))
}

/// Paden–Kahan subproblem 1: the angle about `w` (through the origin) that turns `u` onto
/// `v`; `None` when `u` lies on the axis (any angle does: the joint is free).
#[inline]
fn sp1(w: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>) -> Option<Angle> {
    let (up, vp) = (u - w * w.dot(u), v - w * w.dot(v));
    if up.norm_squared() < EPS * EPS || vp.norm_squared() < EPS * EPS {
        return None;
    }
    Some(Angle::of(up.dot(&vp), w.dot(&up.cross(&vp))))
}

/// [`sp1`] in lanes: the turn about the unit `w` that takes `u` onto `v` (each lane's pair,
/// both already across `w`), and the mask of the lanes where both are long enough to tell;
/// elsewhere the joint is free and keeps its `current` value.
#[inline(always)]
fn sp1_lanes<L: Lane>(w: &Vector3<f64>, u: &V3<L>, v: &V3<L>, current: f64) -> (Turn<L>, L) {
    let eps2 = L::from(EPS * EPS);
    let found = u.dot(u).ge(eps2) & v.dot(v).ge(eps2);
    let t = Turn::of(u.dot(v), u.crossed_by(w).dot(v));
    if found.bits() == L::FULL {
        return (t, found);
    }
    let now = Angle::new(current);
    (Turn { c: found.pick(t.c, now.c.into()), s: found.pick(t.s, now.s.into()) }, found)
}

/// The roots of `a cos θ + b sin θ = c`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Roots {
    /// No θ: out of reach.
    None,
    /// Every θ (a = b = c = 0): the joint is free.
    Any,
    /// Two roots.
    Two([Angle; 2]),
    /// One (a tangent): `c` is `+√(a² + b²)` (stretched) or `−√(a² + b²)` (folded).
    One(Angle, Fold),
}

impl Roots {
    /// The roots, or the free joint's `current` value, as a list of up to two.
    fn or_free(self, current: f64) -> ArrayVec<Angle, 2> {
        let mut out = ArrayVec::new();
        match self {
            Roots::Two(r) => out.extend(r),
            Roots::One(r, _) => out.push(r),
            Roots::Any => out.push(Angle::new(current)),
            Roots::None => {}
        }
        out
    }
}

/// The roots of `a cos θ + b sin θ = c`: θ = φ ± δ with cos φ = a/h, sin φ = b/h
/// (h = √(a² + b²)) and cos δ = c/h, as cosines and sines.
fn trig(a: f64, b: f64, c: f64) -> Roots {
    Trig::new(a, b).roots(c)
}

/// [`trig`] for fixed `a` and `b` (the elbow's), with what depends on them alone worked out.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Trig {
    /// 1/h, or 0 when h vanishes (a = b = 0).
    inv_h: f64,
    /// cos φ, sin φ.
    cp: f64,
    sp: f64,
}

impl Trig {
    #[inline]
    fn new(a: f64, b: f64) -> Trig {
        let h = (a * a + b * b).sqrt();
        if h < EPS {
            return Trig { inv_h: 0.0, cp: 1.0, sp: 0.0 };
        }
        let inv_h = 1.0 / h;
        Trig { inv_h, cp: a * inv_h, sp: b * inv_h }
    }

    #[inline]
    fn roots(self, c: f64) -> Roots {
        if self.inv_h == 0.0 {
            return if c.abs() < 1e-7 { Roots::Any } else { Roots::None };
        }
        let x = c * self.inv_h;
        if x.abs() > 1.0 + 1e-9 {
            return Roots::None;
        }
        let x = x.clamp(-1.0, 1.0);
        let (cp, sp, sd) = (self.cp, self.sp, (1.0 - x * x).sqrt());
        if sd < 1e-7 {
            // A tangent: δ is 0 or π, within rounding (up to 1e-8 rad from an exact ±1).
            let fold = if x > 0.0 { Fold::Stretched } else { Fold::Folded };
            let k = x.signum();
            return Roots::One(Angle { c: cp * k, s: sp * k }, fold);
        }
        Roots::Two([Angle { c: cp * x - sp * sd, s: sp * x + cp * sd }, Angle { c: cp * x + sp * sd, s: sp * x - cp * sd }])
    }

    /// [`Trig::roots`] in four lanes at once: each lane's two roots (the second a copy of the
    /// first's where `one`), as masks of the lanes where any root exists, where there is one
    /// only (a tangent), and where that tangent is stretched (c > 0).
    #[inline(always)]
    fn roots4(self, c: wide::f64x4) -> LaneRoots {
        type L = wide::f64x4;
        if self.inv_h == 0.0 {
            // No equation (a = b = 0): any θ where c vanishes, taken as 0.
            let zero = Turn { c: L::from(1.0), s: L::from(0.0) };
            return LaneRoots { reached: c.abs().lt(L::from(1e-7)).bits(), one: 0xF, stretched: 0, roots: [zero, zero] };
        }
        let x = c * self.inv_h;
        let reached = L::from(1.0 + 1e-9).ge(x.abs()).bits();
        let x = x.max(L::from(-1.0)).min(L::from(1.0));
        let (cp, sp, sd) = (self.cp, self.sp, (L::from(1.0) - x * x).sqrt());
        // A tangent (δ within 1e-8 rad of 0 or π): one root, at φ or φ + π.
        let one = sd.lt(L::from(1e-7));
        let stretched = L::from(0.0).lt(x);
        let k = stretched.pick(L::from(1.0), L::from(-1.0));
        let first = Turn { c: one.pick(k * cp, x * cp - sd * sp), s: one.pick(k * sp, x * sp + sd * cp) };
        let second = Turn { c: x * cp + sd * sp, s: x * sp - sd * cp };
        LaneRoots { reached, one: one.bits(), stretched: stretched.bits(), roots: [first, second] }
    }
}

/// [`Trig::roots4`]'s answer: lane masks (bit k for lane k) and the roots.
struct LaneRoots {
    reached: u32,
    one: u32,
    stretched: u32,
    roots: [Turn<wide::f64x4>; 2],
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

/// A unit vector perpendicular to the unit `w` (what a turn about `w` is read off).
fn across(w: &Vector3<f64>) -> Vector3<f64> {
    let side = if w.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    (side - w * w.dot(&side)).normalize()
}

/// Rodrigues' coefficients of `n · rot(w, θ) v = A cos θ + B sin θ + C`.
fn coefficients(n: &Vector3<f64>, w: &Vector3<f64>, v: &Vector3<f64>) -> (f64, f64, f64) {
    let (nw, wv) = (n.dot(w), w.dot(v));
    (n.dot(v) - nw * wv, n.dot(&w.cross(v)), nw * wv)
}

/// The elbow's constants: joints 2 and 3 take a point `x` fixed in link 3 to a target; in
/// the plane across their axes, `|l + rot(w3, q3) u|` must be the target's distance.
#[derive(Debug, Clone)]
struct Elbow {
    /// `a cos q3 + b sin q3 = ½ (|d|² − |l|² − |u|²)` with a = l·u, b = l·(w3 × u): [`trig`]'s
    /// constants for them (u = x − r3 and l = r3 − r2 across joint 2's axis; x: the point
    /// joints 2 and 3 place, fixed in link 3, root frame at q = 0).
    trig: Trig,
    /// How near and how far from joint 2's axis it places x: ||l| − |u|| and |l| + |u|, m.
    span: (f64, f64),
    /// |l|² + |u|².
    lu2: f64,
    /// The elbow's point x (link 3) about joint 3's line, from r3; and joint 3's point about
    /// joint 2's axis, from r2 (where the elbow is).
    x_3: Fixed,
    r3_2: Fixed,
}

/// A candidate's branch index into [`BRANCHES`] from its (back, down, flip) bits, and the
/// first singularity that applies: the shoulder over the base, a one-root elbow, the wrist
/// aligned.
fn label([back, down, flip]: [bool; 3], shoulder: bool, fold: Option<Fold>, aligned: bool) -> (usize, Option<Singular>) {
    let singular = shoulder.then_some(Singular::Shoulder).or(fold.map(Singular::Elbow)).or(aligned.then_some(Singular::Wrist));
    (usize::from(back) * 4 + usize::from(down) * 2 + usize::from(flip), singular)
}

/// The candidates of one pose, at most eight, ready for the FK check: lane k of joint j is
/// candidate k's joint j, as a cosine and sine (of unit norm to a few 1e-16: square roots
/// and products of unit pairs) and as an angle in (−π, π] (unused lanes: angle 0).
#[derive(Debug, Clone)]
struct Set {
    n: usize,
    turns: Turns,
    angles: [[f64; 8]; 6],
    /// (back, down, flip) bits: the index into [`BRANCHES`].
    branch: [usize; 8],
    singular: [Option<Singular>; 8],
}

impl Set {
    fn new() -> Set {
        Set { n: 0, turns: Turns { c: [[1.0; 8]; 6], s: [[0.0; 8]; 6] }, angles: [[0.0; 8]; 6], branch: [0; 8], singular: [None; 8] }
    }

    /// One more candidate: each joint's (cosine, sine) and angle, and its [`label`].
    #[inline(always)]
    fn push(&mut self, turns: [(f64, f64); 6], angles: [f64; 6], (branch, singular): (usize, Option<Singular>)) {
        let m = self.n;
        for (j, ((c, s), a)) in turns.into_iter().zip(angles).enumerate() {
            (self.turns.c[j][m], self.turns.s[j][m], self.angles[j][m]) = (c, s, a);
        }
        (self.branch[m], self.singular[m]) = (branch, singular);
        self.n += 1;
    }
}

/// Joint 1's one or two values, whether each is the back branch, and whether joint 1 is free (the shoulder over the base: its one value is the current one).
struct Shoulders {
    q1: ArrayVec<Angle, 2>,
    back: [bool; 2],
    free: bool,
}

/// What the three-parallel family's lanes turn, worked out once per arm: fixed vectors
/// about fixed axes ([`Fixed`]), and joint 5's equation.
#[derive(Debug, Clone)]
struct Parallel {
    /// Joint 5: `n·rot(w5, q5) w6 = A cos + B sin + C`: (A, B) as [`Trig`], and C.
    joint5: Trig,
    joint5_c: f64,
    /// n and a unit vector across it, turned back by joint 5: R5ᵀ n, R5ᵀ v.
    n5: Fixed,
    v5: Fixed,
    /// v, and n × v: joints 2–4's sum is read off v's image (Paden–Kahan 1 about n).
    v: Vector3<f64>,
    nv: Vector3<f64>,
    /// The point of axis 4 fixed in link 4 (r4), turned back by joint 5 about its line:
    /// from r5, the joint's point.
    r4_5: Fixed,
    /// The signs of joints 3 and 4's axes along joint 2's.
    signs: (f64, f64),
}

/// What the spherical wrist's lanes need, worked out once per arm: Paden–Kahan 2 for
/// joints 4 and 5 (z = rot(w5, q5) w6 = rot(w4, −q4) A w6 lies on both cones), then 1 for
/// joint 6.
#[derive(Debug, Clone)]
struct Wrist {
    /// w4 · w5, and 1/((w4 · w5)² − 1).
    c45: f64,
    inv_den: f64,
    /// w5 · w6.
    w5w6: f64,
    /// w4 × w5, and 1/|w4 × w5|².
    cross: Vector3<f64>,
    inv_cross2: f64,
    /// w6 across w5, and w5 × that: joint 5 is read off them.
    p5: Vector3<f64>,
    w5p5: Vector3<f64>,
    /// A unit vector across w6, and w6 × it: joint 6 is read off them.
    v: Vector3<f64>,
    w6v: Vector3<f64>,
}

/// How the last joints are solved: the family, with what its lanes need.
#[derive(Debug, Clone)]
enum Form {
    SphericalWrist(Wrist),
    ThreeParallel(Parallel),
}

/// Closed-form IK for a 6-DOF chain of one of the [`Family`] kinds.
#[derive(Debug, Clone)]
pub struct Closed6 {
    chain: Chain,
    form: Form,
    /// Each joint's axis (unit) and a point on it, in the root frame at q = 0.
    w: [Vector3<f64>; 6],
    r: [Vector3<f64>; 6],
    /// The tip's pose at q = 0, inverted.
    m_inv: Isometry3<f64>,
    /// The point the last joints do not move: the wrist centre (spherical) or where axes 5
    /// and 6 meet (three parallel), at q = 0.
    center: Vector3<f64>,
    /// Joint 1's "forward" (unit): the way the arm reaches in its own plane at q = 0, across
    /// joint 1's axis and across the lateral offset (along joint 2's axis). Joint 1's two
    /// roots put the centre on either side of it: one is the front branch, one the back.
    forward: Vector3<f64>,
    /// Joint 1's equation `n·(E1⁻¹ p − r2) = n·(centre − r2)` (n: joint 2's axis), linear in
    /// v = p − r1 (p: where the centre must go): `(a, b, c, k)` with
    /// `v·a cos q1 + v·b sin q1 = k − v·c`.
    joint1: (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64),
    /// Joint 5's value that lays axis 6 along axis 4 (the wrist aligned): a wrist is flipped
    /// when joint 5 is turned the negative way from it (sin (q5 − this) < 0).
    wrist_zero: Angle,
    elbow: Elbow,
    /// The FK every candidate is checked with.
    fk: Fk8,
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
        // Across joint 1's axis, the centre sits at a fixed offset along joint 2's axis's
        // share of that plane (`side`): what is left of it is the reach, whose sign tells the
        // two roots of joint 1 apart. (From the centre's bearing alone, a centre nearer the
        // base axis than twice that offset had both roots "front".)
        let side = (w[1] - w[0] * w[0].dot(&w[1])).normalize();
        let reach = off - w[0] * w[0].dot(&off);
        let reach = reach - side * side.dot(&reach);
        let forward = if reach.norm() > EPS { reach.normalize() } else { w[0].cross(&side) };
        // The FK the candidates are checked with must be the chain's: eight configurations
        // spread over every joint's turn, compared with `Chain::fk_unchecked` (a DH table is
        // the chain's FK exactly; this guards the extraction, once per arm).
        let fk = Fk8::new(chain);
        let probes: [[f64; 8]; 6] = std::array::from_fn(|j| std::array::from_fn(|k| ((j * 8 + k) as f64 * 2.399_963).sin() * 3.0));
        for (k, pose) in fk.poses(&probes).iter().enumerate() {
            let q: [f64; 6] = std::array::from_fn(|j| probes[j][k]);
            let want = chain.fk_unchecked(&q);
            let (dp, dr) = ((want.translation.vector - pose.translation.vector).norm(), want.rotation.angle_to(&pose.rotation));
            if dp > 1e-9 || dr > 1e-9 {
                return na(format!("its DH table does not reproduce its FK at {q:?} ({dp:.1e} m, {dr:.1e} rad)"));
            }
        }
        let n = w[1];
        // n·rot(w1, −q1) v = A cos q1 − B sin q1 + C (coefficients, with the sign of the
        // inverse turn), each of A, B, C linear in v = p − r1.
        let nw = n.dot(&w[0]);
        let joint1 = (n - w[0] * nw, -(n.cross(&w[0])), w[0] * nw, n.dot(&(center - r[0])));
        // The point joints 2 and 3 place: the wrist centre, or the point of axis 4 fixed in
        // link 4 (three parallel).
        let x = if family == Family::SphericalWrist { center } else { r[3] };
        let perp = |v: Vector3<f64>| v - n * n.dot(&v);
        let (u, l) = (perp(x - r[2]), perp(r[2] - r[1]));
        let (a, b) = (l.dot(&u), l.dot(&w[2].cross(&u)));
        let elbow = Elbow {
            trig: Trig::new(a, b),
            span: ((l.norm() - u.norm()).abs(), l.norm() + u.norm()),
            lu2: l.norm_squared() + u.norm_squared(),
            x_3: Fixed::new(&w[2], &(x - r[2])),
            r3_2: Fixed::new(&n, &(r[2] - r[1])),
        };
        let form = match family {
            Family::ThreeParallel => {
                let (ca, cb, cc) = coefficients(&n, &w[4], &w[5]);
                let v = across(&n);
                Form::ThreeParallel(Parallel {
                    joint5: Trig::new(ca, cb),
                    joint5_c: cc,
                    n5: Fixed::new(&w[4], &n),
                    v5: Fixed::new(&w[4], &v),
                    v,
                    nv: n.cross(&v),
                    r4_5: Fixed::new(&w[4], &(r[3] - r[4])),
                    signs: (w[2].dot(&n).signum(), w[3].dot(&n).signum()),
                })
            }
            Family::SphericalWrist => {
                let (c45, cross) = (w[3].dot(&w[4]), w[3].cross(&w[4]));
                let p5 = w[5] - w[4] * w[4].dot(&w[5]);
                let v = across(&w[5]);
                Form::SphericalWrist(Wrist {
                    c45,
                    inv_den: 1.0 / (c45 * c45 - 1.0),
                    w5w6: w[4].dot(&w[5]),
                    cross,
                    inv_cross2: 1.0 / cross.norm_squared(),
                    p5,
                    w5p5: w[4].cross(&p5),
                    v,
                    w6v: w[5].cross(&v),
                })
            }
        };
        Ok(Closed6 {
            chain: chain.clone(),
            form,
            w,
            r,
            m_inv: m.inverse(),
            center,
            forward,
            joint1,
            // Both axes turn with joint 4's frame: at q = 0 they are w4 and w6, and joint 5
            // turns w6 about w5 (both families have axis 6 across axis 5).
            wrist_zero: sp1(&w[4], &w[5], &w[3]).unwrap_or(Angle { c: 1.0, s: 0.0 }),
            elbow,
            fk,
        })
    }

    /// The chain it solves.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Which family it found.
    pub fn family(&self) -> Family {
        match self.form {
            Form::SphericalWrist(_) => Family::SphericalWrist,
            Form::ThreeParallel(_) => Family::ThreeParallel,
        }
    }

    /// Every closed-form candidate for a full pose, before wrapping, limits and the FK
    /// check; `current` fills joints a singularity leaves free.
    pub fn candidates(&self, target: &Isometry3<f64>, current: &[f64]) -> Result<Candidates, IkError> {
        let set = self.set(target, current)?;
        Ok((0..set.n)
            .map(|k| Candidate {
                q: std::array::from_fn(|j| set.angles[j][k]),
                branch: BRANCHES[set.branch[k]],
                singular: set.singular[k].map(Singular::describe),
            })
            .collect())
    }

    /// Every branch of a full pose, each wrapped to the equivalent angles nearest `current`
    /// within the limits ([`ik::wrap_nearest`]) and confirmed by FK within `tol`, shoulder
    /// by shoulder in the order they are found; `JointLimits` or `Singular` when none passes.
    ///
    /// The FK check ([`Fk8`], the chain's DH table) evaluates each joint at the cosine and
    /// sine the subproblems solved for: the returned angle is their `atan2` plus whole turns,
    /// which is checked here too, so those are its cosine and sine to rounding (a few
    /// 1e-16), and no `sin_cos` is spent re-deriving them (it was a fifth of the time).
    pub fn solve(&self, target: &Isometry3<f64>, current: &[f64], tol: &Tolerance) -> Result<Vec<Solution>, IkError> {
        let mut out = Vec::with_capacity(8);
        self.solve_into(target, current, tol, &mut out)?;
        Ok(out)
    }

    /// [`Closed6::solve`], appending to `out`.
    pub fn solve_into(&self, target: &Isometry3<f64>, current: &[f64], tol: &Tolerance, out: &mut Vec<Solution>) -> Result<(), IkError> {
        use std::f64::consts::TAU;
        type L8 = wide::f64x8;
        let set = self.set(target, current)?;
        let mut q = set.angles;
        // Lanes whose wrapped angles are their raw ones plus whole turns, within the limits.
        let mut kept = (1u32 << set.n) - 1;
        for ((q, joint), &now) in q.iter_mut().zip(self.chain.joints()).zip(current) {
            // Most angles are their own nearest, inside the limits ([`ik::wrap_nearest`]'s
            // first case): eight compared at once, the others wrapped one by one.
            let a = L8::from(*q);
            let near = L8::from(std::f64::consts::PI).ge((a - L8::from(now)).abs());
            let inside = a.ge(L8::from(joint.lower)) & L8::from(joint.upper).ge(a);
            let far = kept & !(near & inside).bits();
            for k in (0..set.n).filter(|&k| far >> k & 1 == 1) {
                let (a, v) = (q[k], ik::wrap_nearest(q[k], now, joint.lower, joint.upper));
                let n = (v - a) / TAU;
                if (n - ik::whole_turns(n)).abs() >= 1e-12 || v < joint.lower - 1e-9 || v > joint.upper + 1e-9 {
                    kept &= !(1 << k);
                }
                q[k] = v;
            }
        }
        let errors = self.fk.errors_at(&set.turns, target);
        let before = out.len();
        for (k, (position_error, rotation_error)) in errors.into_iter().enumerate().take(set.n) {
            let q: [f64; 6] = std::array::from_fn(|j| q[j][k]);
            if kept >> k & 1 == 1 && position_error <= tol.position && rotation_error <= tol.rotation {
                out.push(Solution {
                    q: ik::Joints::from_slice(&q),
                    position_error,
                    rotation_error,
                    branch: Some(BRANCHES[set.branch[k]]),
                    singular: set.singular[k].map(Singular::describe),
                    ..Solution::default()
                });
            }
        }
        if out.len() == before {
            let wrapped = (0..set.n).map(|k| (std::array::from_fn::<f64, 6, _>(|j| q[j][k]), BRANCHES[set.branch[k]]));
            return Err(ik::limit_error(&self.chain, wrapped));
        }
        Ok(())
    }

    /// The candidates of a pose.
    fn set(&self, target: &Isometry3<f64>, current: &[f64]) -> Result<Set, IkError> {
        let t = target.translation.vector;
        if !t.iter().all(|v| v.is_finite()) || !target.rotation.coords.iter().all(|v| v.is_finite()) {
            return Err(KinematicsError::NotFinite { joint: "target".into(), value: f64::NAN }.into());
        }
        if current.len() != 6 {
            return Err(ik::IkError::Input(KinematicsError::WrongLength {
                expected: 6,
                got: current.len(),
                names: self.chain.joint_names().join(", "),
            }));
        }
        let (w, r) = (&self.w, &self.r);
        let g = target * self.m_inv; // = E1 … E6
        let gr = g.rotation.to_rotation_matrix().into_inner();
        // Where the centre must go.
        let p = (g * Point3::from(self.center)).coords;
        // Joint 1: the parallel joints keep the centre's offset along their axis (n).
        let v = p - r[0];
        let (ja, jb, jc, rhs) = &self.joint1;
        let roots = trig(v.dot(ja), v.dot(jb), rhs - v.dot(jc));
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
        let q1 = roots.or_free(current[0]);
        // Front or back: joint 1 turns the arm's forward direction away from the target.
        let mut back = [false; 2];
        for (back, q1) in back.iter_mut().zip(&q1) {
            *back = spin(&w[0], *q1, &self.forward).dot(&(p - r[0])) < 0.0;
        }
        let shoulders = Shoulders { q1, back, free: roots == Roots::Any };
        match &self.form {
            Form::ThreeParallel(par) => self.three_parallel(par, &gr, &g.translation.vector, &shoulders, current),
            Form::SphericalWrist(wrist) => self.spherical(wrist, &gr, &p, &shoulders, current),
        }
    }

    /// No candidate: the centre `dist` from joint 2's axis, out of the elbow's span, if that
    /// is why, else the wrist.
    fn out_of_reach(&self, dist: Option<f64>) -> IkError {
        let (lo, hi) = self.elbow.span;
        let reason = match dist {
            Some(dist) => {
                format!("the {} would be {dist:.4} m from joint 2's axis; the arm reaches from {lo:.4} to {hi:.4} m", self.center_name())
            }
            None => "no wrist turn gives that orientation".to_string(),
        };
        IkError::OutsideWorkspace { reason }
    }

    /// The three-parallel family, every branch at once in SIMD lanes, for the target
    /// G = E1 … E6 (rotation `gr`, translation `gt`). `shoulders` are joint 1's
    /// values (one or two); the four lanes of the middle stage are (q1, q5) pairs, lane
    /// 2a + b for q1 `a` and q5 root `b`; the eight of the last are those with either root of
    /// the elbow, lane i + 4e for root `e`. A lane whose subproblem has no solution is
    /// dropped at the end.
    fn three_parallel(
        &self,
        par: &Parallel,
        gr: &Matrix3<f64>,
        gt: &Vector3<f64>,
        shoulders: &Shoulders,
        current: &[f64],
    ) -> Result<Set, IkError> {
        type L4 = wide::f64x4;
        let (w, r, n) = (&self.w, &self.r, &self.w[1]);
        let g6 = gr * w[5];
        // Joint 1, then joint 5 for each: n·(axis 6's direction) changes only with q5, where
        // d = R1ᵀ R_target w6. Scalar: one or two values each.
        let (mut q1c, mut q1s, mut q5c, mut q5s) = ([1.0; 4], [0.0; 4], [1.0; 4], [0.0; 4]);
        let mut a1n = [[0.0; 4]; 3];
        let mut lanes = 0u32;
        for (a, &q1) in shoulders.q1.iter().enumerate() {
            let d = spin(&w[0], q1.inv(), &g6);
            // nᵀ R5 R6 = nᵀ A1 (A1 = R1ᵀ R_target), so R6ᵀ (R5ᵀ n) = A1ᵀ n.
            let an = gr.tr_mul(&spin(&w[0], q1, n));
            for (b, q5) in par.joint5.roots(n.dot(&d) - par.joint5_c).or_free(current[4]).into_iter().enumerate() {
                let i = 2 * a + b;
                (q1c[i], q1s[i], q5c[i], q5s[i]) = (q1.c, q1.s, q5.c, q5.s);
                for (row, v) in a1n.iter_mut().zip(an.iter()) {
                    row[i] = *v;
                }
                lanes |= 1 << i;
            }
        }
        let eps2 = L4::from(EPS * EPS);
        let q1 = Turn { c: L4::from(q1c), s: L4::from(q1s) };
        let q5 = Turn { c: L4::from(q5c), s: L4::from(q5s) };
        let flips = self.flips(q5);
        let a1n = V3 { x: L4::from(a1n[0]), y: L4::from(a1n[1]), z: L4::from(a1n[2]) };
        // Joint 6 (Paden–Kahan 1 about w6): takes A1ᵀ n onto R5ᵀ n; free (the current value)
        // where the wrist is aligned.
        let (q6, found6) = sp1_lanes(&w[5], &a1n.across(&w[5]), &par.n5.at(q5.inv()).across(&w[5]), current[5]);
        // Joints 2–4 turn about n by their sum: read off A1 R6ᵀ R5ᵀ v.
        let rv = par.v5.at(q5.inv()).spun(&w[5], q6.inv()).rotated(gr).spun(&w[0], q1.inv()).across(n);
        let summed = rv.dot(&rv).ge(eps2).bits();
        let sum = Turn::of(rv.dot_c(&par.v), rv.dot_c(&par.nv));
        // The point of axis 4 fixed in link 4 lands where joints 1–3 put it:
        // p4 = G E6⁻¹ E5⁻¹ r4, then turned back by joint 1; `to` from joint 2's point.
        let x = par.r4_5.at(q5.inv()).offset(&(r[4] - r[5])).spun(&w[5], q6.inv()).offset(&r[5]);
        let to = x.rotated(gr).offset(&(gt - r[0])).spun(&w[0], q1.inv()).offset(&(r[0] - r[1]));
        // The elbow: |l + rot(w3, q3) u|² = |d|² (d: `to` across n), roots of
        // a cos q3 + b sin q3 = c.
        let (e, d) = (&self.elbow, to.across(n));
        let elbow = e.trig.roots4((d.dot(&d) - L4::from(e.lu2)) * 0.5);
        // The side of the shoulder–target line that is up (see `joint2`).
        let across_line = to.crossed_by(n);
        let upward = across_line.dot_c(&w[0]);
        // Last stage: lane i + 4e is lane i's elbow root e.
        let q3 = elbow.roots[0].join(&elbow.roots[1]);
        let (q2, placed, downs) = self.joint2(q3, &d.twice(), &across_line.twice(), join(upward, upward));
        // q4 = s4 (sum − q2 − s3 q3), as a product of unit complex numbers.
        let (s3, s4) = par.signs;
        let q4 = sum.join(&sum).plus(q2.inv()).plus(q3.signed(-s3)).signed(s4);
        // The angles: joint 1's one or two, joints 5 and 6's four each in one call, and
        // joints 2–4's eight each.
        let q1a = wide::f64x2::from([q1s[0], q1s[2]]).atan2(wide::f64x2::from([q1c[0], q1c[2]])).to_array();
        let q56 = join(q5.s, q6.s).atan2(join(q5.c, q6.c)).to_array();
        let (q2a, q3a, q4a) = (q2.s.atan2(q2.c).to_array(), q3.s.atan2(q3.c).to_array(), q4.s.atan2(q4.c).to_array());
        let (q2c, q2s, q3c, q3s, q4c, q4s) =
            (q2.c.to_array(), q2.s.to_array(), q3.c.to_array(), q3.s.to_array(), q4.c.to_array(), q4.s.to_array());
        let (q6c, q6s) = (q6.c.to_array(), q6.s.to_array());
        // Gather the lanes that hold a candidate, in the order of nested loops (q1, q5, q3).
        let bit = |mask: u32, lane: usize| mask >> lane & 1 == 1;
        let (stage, free6) = (lanes & summed & elbow.reached, !found6.bits());
        let mut set = Set::new();
        for i in (0..4).filter(|&i| bit(stage, i)) {
            for k in [i, i + 4] {
                if (k > i && bit(elbow.one, i)) || !bit(placed, k) {
                    continue;
                }
                let cs = [(q1c[i], q1s[i]), (q2c[k], q2s[k]), (q3c[k], q3s[k]), (q4c[k], q4s[k]), (q5c[i], q5s[i]), (q6c[i], q6s[i])];
                let qs = [q1a[i / 2], q2a[k], q3a[k], q4a[k], q56[i], q56[4 + i]];
                let fold = bit(elbow.one, i).then(|| if bit(elbow.stretched, i) { Fold::Stretched } else { Fold::Folded });
                let bits = [shoulders.back[i / 2], bit(downs, k), bit(flips, i)];
                set.push(cs, qs, label(bits, shoulders.free, fold, bit(free6, i)));
            }
        }
        if set.n == 0 {
            // Out of the elbow's reach (the last such lane says how far), or no wrist turn.
            let unreached = (0..4).rev().find(|&i| bit(lanes & summed & !elbow.reached, i));
            return Err(self.out_of_reach(unreached.map(|i| d.dot(&d).to_array()[i].sqrt())));
        }
        Ok(set)
    }

    /// The lanes whose joint-5 value flips the wrist: turned the negative way from
    /// `wrist_zero`, sin (q5 − wrist_zero) < 0.
    #[inline(always)]
    fn flips<L: Lane>(&self, q5: Turn<L>) -> u32 {
        let z = self.wrist_zero;
        (q5.s * z.c - q5.c * z.s).lt(L::from(0.0)).bits()
    }

    fn center_name(&self) -> &'static str {
        match self.form {
            Form::SphericalWrist(_) => "wrist centre",
            Form::ThreeParallel(_) => "point where axes 5 and 6 meet",
        }
    }

    /// Joint 2 for the elbow's roots `q3` (Paden–Kahan 1 about n: it takes the elbow's point
    /// onto the target, `d` being the target from joint 2's point, across n), as lane masks
    /// of where it is found and of where the elbow is down.
    ///
    /// Down: the elbow is on the lower side of the shoulder–target line, in the plane across
    /// n: the side of `m` = n × (the target from joint 2's point) that joint 1's axis points
    /// away from (`upward` = m · w1 < 0). The two roots are mirror images across the line:
    /// one is up, the other down. (Judged by joint 1's axis alone, a target near that axis
    /// had both elbows "up".)
    #[inline(always)]
    fn joint2<L: Lane>(&self, q3: Turn<L>, d: &V3<L>, m: &V3<L>, upward: L) -> (Turn<L>, u32, u32) {
        let (n, r, e) = (&self.w[1], &self.r, &self.elbow);
        let up = e.x_3.at(q3).offset(&(r[2] - r[1])).across(n);
        let eps2 = L::from(EPS * EPS);
        let placed = (up.dot(&up).ge(eps2) & d.dot(d).ge(eps2)).bits();
        let q2 = Turn::of(up.dot(d), up.crossed_by(n).dot(d));
        let downs = (e.r3_2.at(q2).dot(m) * upward).lt(L::from(0.0)).bits();
        (q2, placed, downs)
    }

    /// The spherical wrist, every branch at once in SIMD lanes. `shoulders` are joint 1's
    /// values (one or two); the four lanes of the middle stage are (q1, q3) pairs, lane
    /// 2a + b for q1 `a` and elbow root `b`; the eight of the last are those with either
    /// root of the wrist (joints 4 and 5, Paden–Kahan 2), lane i + 4e for root `e`. A lane
    /// whose subproblem has no solution is dropped at the end.
    fn spherical(&self, wr: &Wrist, gr: &Matrix3<f64>, p: &Vector3<f64>, shoulders: &Shoulders, current: &[f64]) -> Result<Set, IkError> {
        type L4 = wide::f64x4;
        type L8 = wide::f64x8;
        let (w, r, e, n) = (&self.w, &self.r, &self.elbow, &self.w[1]);
        // What the wrist turns, in the root frame: the target's rotation applied to w6 and
        // to a vector across it.
        let (g6, gv) = (gr * w[5], gr * wr.v);
        // Joint 1, then the elbow's equation for each (scalar: one or two values each).
        let (mut q1c, mut q1s, mut q3c, mut q3s) = ([1.0; 4], [0.0; 4], [1.0; 4], [0.0; 4]);
        let (mut to, mut a6, mut av) = ([[0.0; 4]; 3], [[0.0; 4]; 3], [[0.0; 4]; 3]);
        let (mut lanes, mut folds) = (0u32, [None; 4]);
        let mut reach = None;
        for (a, &q1) in shoulders.q1.iter().enumerate() {
            let target = turn(&w[0], &r[0], q1.inv(), p) - r[1];
            let d = target - n * n.dot(&target);
            // |l + rot(w3, q3) u|² = |d|²; rot about w3 (±w2) keeps the plane.
            let roots = e.trig.roots(0.5 * (d.norm_squared() - e.lu2));
            let fold = match roots {
                Roots::None => {
                    reach = Some(d.norm());
                    continue;
                }
                Roots::One(_, fold) => Some(fold),
                _ => None,
            };
            let (g6a, gva) = (spin(&w[0], q1.inv(), &g6), spin(&w[0], q1.inv(), &gv));
            for (b, q3) in roots.or_free(0.0).into_iter().enumerate() {
                let i = 2 * a + b;
                (q1c[i], q1s[i], q3c[i], q3s[i], folds[i]) = (q1.c, q1.s, q3.c, q3.s, fold);
                for (j, ((to, a6), av)) in to.iter_mut().zip(&mut a6).zip(&mut av).enumerate() {
                    (to[i], a6[i], av[i]) = (target[j], g6a[j], gva[j]);
                }
                lanes |= 1 << i;
            }
        }
        let v3 = |c: &[[f64; 4]; 3]| V3 { x: L4::from(c[0]), y: L4::from(c[1]), z: L4::from(c[2]) };
        let q3 = Turn { c: L4::from(q3c), s: L4::from(q3s) };
        let to = v3(&to);
        let across_line = to.crossed_by(n);
        let (q2, placed, downs) = self.joint2(q3, &to.across(n), &across_line, across_line.dot_c(&w[0]));
        // a = (R1 R2 R3)ᵀ R_target: what joints 4–6 must turn, applied to w6 and to v.
        let undo = |v: V3<L4>| v.spun(&w[1], q2.inv()).spun(&w[2], q3.inv());
        let (aw6, av) = (undo(v3(&a6)), undo(v3(&av)));
        // Joints 4 and 5: z = w4 α + w5 β ± (w4 × w5) γ.
        let (w4q, c) = (aw6.dot_c(&w[3]), wr.c45);
        let alpha = (L4::from(c * wr.w5w6) - w4q) * wr.inv_den;
        let beta = (w4q * c - L4::from(wr.w5w6)) * wr.inv_den;
        let g2 = (L4::from(1.0) - alpha * alpha - beta * beta - alpha * beta * (2.0 * c)) * wr.inv_cross2;
        let turnable = g2.ge(L4::from(-1e-9)).bits();
        // One root where the cones touch. g² carries the rounding of unit vectors (~1e-16),
        // so g below 1e-7 is a touch (the wrist aligned to within 1e-7 rad), as the elbow's
        // tangent is taken in `Trig::roots`: a test on g below 1e-9 never fired, and gave
        // q5 = ±1.5e-8 rad for an aligned wrist.
        let touch = g2.lt(L4::from(1e-14));
        let g = touch.pick(L4::from(0.0), g2.sqrt());
        let single = touch.bits();
        let base = V3 { x: alpha * w[3].x + beta * w[4].x, y: alpha * w[3].y + beta * w[4].y, z: alpha * w[3].z + beta * w[4].z };
        let z = base.twice().plus_c(&wr.cross, join(g, -g));
        // Joint 5 turns w6 onto z; joint 4 turns z onto A w6 (free where they line up: the
        // wrist aligned, joint 4 where it was); joint 6 turns what is left.
        let eps2 = L8::from(EPS * EPS);
        let z5 = z.across(&w[4]);
        let found5 = z5.dot(&z5).ge(eps2).bits();
        let q5 = Turn::of(z5.dot_c(&wr.p5), z5.dot_c(&wr.w5p5));
        let (q4, found4) = sp1_lanes(&w[3], &z.across(&w[3]), &aw6.twice().across(&w[3]), current[3]);
        let left = av.twice().spun(&w[3], q4.inv()).spun(&w[4], q5.inv()).across(&w[5]);
        let found6 = left.dot(&left).ge(eps2).bits();
        let q6 = Turn::of(left.dot_c(&wr.v), left.dot_c(&wr.w6v));
        let flips = self.flips(q5);
        // The angles: joint 1's one or two, joints 2 and 3's four each in one call, and
        // joints 4–6's eight each.
        let q1a = wide::f64x2::from([q1s[0], q1s[2]]).atan2(wide::f64x2::from([q1c[0], q1c[2]])).to_array();
        let q23 = join(q2.s, q3.s).atan2(join(q2.c, q3.c)).to_array();
        let (q4a, q5a, q6a) = (q4.s.atan2(q4.c).to_array(), q5.s.atan2(q5.c).to_array(), q6.s.atan2(q6.c).to_array());
        let (q2c, q2s) = (q2.c.to_array(), q2.s.to_array());
        let (q4c, q4s, q5c, q5s, q6c, q6s) =
            (q4.c.to_array(), q4.s.to_array(), q5.c.to_array(), q5.s.to_array(), q6.c.to_array(), q6.s.to_array());
        // Gather the lanes that hold a candidate, in the order of nested loops (q1, q3, q5).
        let bit = |mask: u32, lane: usize| mask >> lane & 1 == 1;
        let (stage, free4) = (lanes & placed & turnable, !found4.bits());
        let mut set = Set::new();
        for i in (0..4).filter(|&i| bit(stage, i)) {
            for k in [i, i + 4] {
                if (k > i && bit(single, i)) || !bit(found5 & found6, k) {
                    continue;
                }
                let cs = [(q1c[i], q1s[i]), (q2c[i], q2s[i]), (q3c[i], q3s[i]), (q4c[k], q4s[k]), (q5c[k], q5s[k]), (q6c[k], q6s[k])];
                let qs = [q1a[i / 2], q23[i], q23[4 + i], q4a[k], q5a[k], q6a[k]];
                let bits = [shoulders.back[i / 2], bit(downs, i), bit(flips, k)];
                set.push(cs, qs, label(bits, shoulders.free, folds[i], bit(free4, k) || bit(single, i)));
            }
        }
        if set.n == 0 {
            return Err(self.out_of_reach(reach));
        }
        Ok(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_roots_of_a_cos_plus_b_sin_are_the_angles_that_solve_it() {
        for (a, b, c) in [(0.3, -0.8, 0.2), (-1.0, 0.0, 0.99), (2.0, 1.0, -1.5), (0.0, 1.0, 0.0)] {
            let Roots::Two(r) = trig(a, b, c) else { panic!("two roots expected for {a} {b} {c}") };
            for t in r {
                assert!((a * t.c + b * t.s - c).abs() < 1e-12 && (t.c * t.c + t.s * t.s - 1.0).abs() < 1e-12);
            }
        }
        assert!(matches!(trig(3.0, 4.0, 5.0), Roots::One(_, Fold::Stretched)));
        assert!(matches!(trig(3.0, 4.0, -5.0), Roots::One(_, Fold::Folded)));
        assert_eq!(trig(3.0, 4.0, 5.1), Roots::None);
        assert_eq!(trig(0.0, 0.0, 0.0), Roots::Any);
    }
}
