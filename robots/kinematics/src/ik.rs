//! Inverse kinematics. Every solution is checked by FK before it is returned: a solver
//! answer that FK does not confirm is never given out.
//!
//! - [`Geometric3Dof`]: closed form for yaw–pitch–pitch arms (`arm_model`): every branch,
//!   shoulder front/back × elbow up/down.
//! - [`Numerical`]: damped least squares (Levenberg–Marquardt with an adaptive damping,
//!   joints clamped to their limits) from the seed, then from random seeds until a budget
//!   of restarts or time runs out. TRAC-IK runs such a Newton solver side by side with an
//!   SQP solver; braco has only the first, with random restarts (see the benchmark).

use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Matrix6, Matrix6xX, UnitQuaternion, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use smallvec::SmallVec;

pub(crate) use crate::solution::{fit_turns, limit_error};
pub use crate::solution::{wrap_nearest, IkError, Joints, Solution, Target, Tolerance};
use crate::{chain::Chain, KinematicsError};

/// Checks a candidate with FK: within tolerance and limits. The one gate every solver's
/// answer passes through.
pub fn confirm(chain: &Chain, q: &[f64], target: &Target, tol: &Tolerance, branch: Option<&'static str>) -> Option<Solution> {
    if chain.check(q).is_err() || !chain.within_limits(q, 1e-9) {
        return None;
    }
    let pose = chain.fk_unchecked(q);
    let position_error = (pose.translation.vector - target.position).norm();
    let rotation_error = target.orientation.map_or(0.0, |r| pose.rotation.angle_to(&r));
    (position_error <= tol.position && rotation_error <= tol.rotation).then(|| Solution {
        q: Joints::from_slice(q),
        position_error,
        rotation_error,
        branch,
        ..Solution::default()
    })
}

/// Sorts solutions nearest first to `current` (Euclidean distance in joint space).
pub fn sort_nearest(solutions: &mut [Solution], current: &[f64]) {
    let dist = |s: &Solution| s.q.iter().zip(current).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    solutions.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
}

/// Up to four (joint angles, branch name), and how many of them there are.
type Candidates = ([([f64; 3], &'static str); 4], usize);

/// A complex number as (re, im): the planar rotations of the closed form are products of
/// these, so that each joint angle costs one `atan2`.
type C = (f64, f64);

#[inline]
fn cmul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

#[inline]
fn conj(a: C) -> C {
    (a.0, -a.1)
}

/// The arguments of eight complex numbers, rad in (−π, π], with `wide`'s `f64x8::atan2`
/// (Agner Fog's vector class library; within 1e-15 rad of libm, see the test). Eight of them
/// took 53–66 ns here, eight libm calls 138–144 ns.
#[inline]
fn args8(z: &[C; 8]) -> [f64; 8] {
    let (re, im) = (z.map(|z| z.0), z.map(|z| z.1));
    wide::f64x8::from(im).atan2(wide::f64x8::from(re)).to_array()
}

/// Closed-form IK for yaw–pitch–pitch arms: joint 1 about the base's vertical, joints 2
/// and 3 parallel to each other and perpendicular to it (`arm_model`, and many teaching
/// arms). Lateral and forward offsets of the shoulder are allowed.
///
/// The geometry is the textbook one (Spong, Hutchinson & Vidyasagar, *Robot Modeling and
/// Control*, §5.3, the elbow manipulator): the waist angle from the target's bearing, then
/// the planar two-link problem by the law of cosines. The angles are written as arguments
/// of products of complex numbers, so that each costs one `atan2` and no other
/// transcendental function.
#[derive(Debug, Clone)]
pub struct Geometric3Dof {
    chain: Chain,
    base: Isometry3<f64>,
    s3: f64,
    e: Vector3<f64>,
    u: Vector3<f64>,
    z: Vector3<f64>,
    p2: (f64, f64),
    lateral: f64,
    l1: f64,
    l2: f64,
    /// e^(−i·g1): joint 2's zero is the upper arm's direction at q = 0, g1 from `up`.
    g1: C,
    /// g1 − g2, rad: joint 3's zero against the forearm's direction.
    g12: f64,
}

impl Geometric3Dof {
    /// Derives the arm's geometry from its chain; `NotApplicable` says why it does not fit.
    pub fn new(chain: &Chain) -> Result<Self, IkError> {
        let na = |why: &str| Err(IkError::NotApplicable(why.to_string()));
        if chain.dof() != 3 {
            return na(&format!("it needs exactly 3 joints, the chain has {}", chain.dof()));
        }
        let js = chain.joints();
        if js.iter().any(|j| j.kind != crate::ChainJointKind::Revolute) {
            return na("all three joints must be revolute");
        }
        // Frame of joint 1 (at q1 = 0) in the root frame; everything else in that frame.
        let base = js[0].origin;
        let z1 = js[0].axis;
        // Each joint's frame at q = 0, where every motion is the identity: the origins' product.
        let mut t = Isometry3::identity();
        let frames: Vec<Isometry3<f64>> = js
            .iter()
            .map(|j| {
                t *= j.origin;
                t
            })
            .collect();
        let tip = t * *chain.tip_offset();
        let inv = base.inverse();
        let a2 = (inv.rotation * frames[1].rotation) * js[1].axis;
        let a3 = (inv.rotation * frames[2].rotation) * js[2].axis;
        let z = z1.normalize();
        if a2.dot(&z).abs() > 1e-9 || a2.cross(&a3).norm() > 1e-9 {
            return na("joints 2 and 3 must be parallel to each other and perpendicular to joint 1");
        }
        // (e, u, z) is right-handed, u = z × e: turning about z by q1 takes e towards u.
        let u = a2.normalize();
        let e = u.cross(&z);
        let p = |iso: &Isometry3<f64>| (inv * iso).translation.vector;
        let (p2, p3, pt) = (p(&frames[1]), p(&frames[2]), p(&tip));
        // Rotations about joints 2 and 3 keep the tip's offset along their axis constant.
        let lat = pt.dot(&u);
        let planar = |v: Vector3<f64>| (v.dot(&e), v.dot(&z));
        let (l1v, l2v) = (planar(p3 - p2), planar(pt - p3));
        let ang = |v: (f64, f64)| v.0.atan2(v.1);
        let len = |v: (f64, f64)| v.0.hypot(v.1);
        let (g1, g2) = (ang(l1v), ang(l2v));
        Ok(Geometric3Dof {
            chain: chain.clone(),
            base,
            s3: a3.dot(&u).signum(),
            e,
            u,
            z,
            p2: planar(p2),
            lateral: lat,
            l1: len(l1v),
            l2: len(l2v),
            g1: (g1.cos(), -g1.sin()),
            g12: g1 - g2,
        })
    }

    /// The chain it solves.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The closed-form candidates (up to four), before limits and the FK check.
    fn candidates(&self, target: &Target) -> Result<Candidates, IkError> {
        if !target.position.iter().all(|v| v.is_finite()) {
            return Err(KinematicsError::NotFinite { joint: "target".into(), value: f64::NAN }.into());
        }
        // The target in joint 1's frame, on the axes (e, u, z).
        let local = self.base.inverse_transform_point(&target.position.into()).coords;
        let (x, y, h) = (local.dot(&self.e), local.dot(&self.u), local.dot(&self.z));
        let horiz2 = x * x + y * y;
        let d = self.lateral;
        if horiz2 < d * d - 1e-12 {
            return Err(IkError::OutsideWorkspace {
                reason: format!("it is {:.4} m from the base axis, closer than the arm's lateral offset {:.4} m", horiz2.sqrt(), d.abs()),
            });
        }
        let rho_abs = (horiz2 - d * d).max(0.0).sqrt();
        let (l1, l2) = (self.l1, self.l2);
        let reach = l1 + l2;
        let inner = (l1 - l2).abs();
        // Every angle of every branch is the argument of one complex number; the eight are
        // gathered first and taken with one vector atan2 (lanes: q1 front, back; elbow bend
        // δ0 front, back; q2 front up/down, back up/down). Unused lanes stay (1, 0) → 0.
        let mut args: [C; 8] = [(1.0, 0.0); 8];
        let mut reachable = [false; 2];
        let mut stretched = [false; 2];
        // Whether the target is ahead of the shoulder (forward > 0) on that side.
        let mut ahead = [false; 2];
        let mut unreachable = None;
        for (k, rho) in [rho_abs, -rho_abs].into_iter().enumerate() {
            // q1 turns the arm-plane point (rho, lateral) onto the target's (x, y):
            // q1 = arg(x + iy) − arg(rho + i·lateral).
            args[k] = cmul((x, y), conj((rho, d)));
            // The planar two-link problem from the shoulder, in (forward, up).
            let dx = (rho - self.p2.0, h - self.p2.1);
            let dist2 = dx.0 * dx.0 + dx.1 * dx.1;
            let dist = dist2.sqrt();
            if dist > reach + 1e-12 || dist < inner - 1e-12 {
                unreachable = Some((dist, inner, reach));
                continue;
            }
            reachable[k] = true;
            ahead[k] = dx.0 >= 0.0;
            // Law of cosines: the elbow's bend δ = ±δ0 has cos δ = c, sin δ = ±s.
            let c = ((dist2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
            let s = (1.0 - c * c).max(0.0).sqrt();
            stretched[k] = s == 0.0;
            args[2 + k] = (c, s);
            // The shoulder–target direction (an angle from `up` towards `forward`), less g1.
            let toward = cmul((dx.1, dx.0), self.g1);
            // The upper arm points off that direction by arg(l1 + l2·e^(iδ)).
            let elbow = (l1 + l2 * c, l2 * s);
            args[4 + 2 * k] = cmul(toward, conj(elbow));
            args[5 + 2 * k] = cmul(toward, elbow);
        }
        let angles = args8(&args);
        let js = self.chain.joints();
        let mut out = [([0.0; 3], ""); 4];
        let mut n = 0;
        for (k, front) in [(0, true), (1, false)] {
            if !reachable[k] {
                continue;
            }
            let (q1, delta0) = (angles[k], angles[2 + k]);
            for (e, sign) in [(0, 1.0), (1, -1.0)] {
                let th2 = angles[4 + 2 * k + e];
                let th3 = sign * delta0 + self.g12;
                // The elbow is above the shoulder–target line ("up") when it is on the
                // counter-clockwise side of it going forward: the side sin δ picks.
                let up = (sign * delta0 > 0.0) == ahead[k];
                let branch = match (front, up) {
                    (true, true) => "front_up",
                    (true, false) => "front_down",
                    (false, true) => "back_up",
                    (false, false) => "back_down",
                };
                out[n] = (
                    [
                        fit_turns(q1, js[0].lower, js[0].upper),
                        fit_turns(th2, js[1].lower, js[1].upper),
                        fit_turns(self.s3 * th3, js[2].lower, js[2].upper),
                    ],
                    branch,
                );
                n += 1;
                if stretched[k] {
                    break; // fully stretched or folded: one elbow solution
                }
            }
        }
        if n == 0 {
            let (dist, inner, reach) = unreachable.unwrap_or_default();
            return Err(IkError::OutsideWorkspace {
                reason: format!("it is {dist:.4} m from the shoulder; the arm reaches from {inner:.4} to {reach:.4} m"),
            });
        }
        Ok((out, n))
    }

    /// Every branch that reaches the target within limits, each confirmed by FK, nearest
    /// first to `current`. Orientation is ignored (3 DOF place the tip only).
    pub fn solve_all(&self, target: &Target, current: &[f64], tol: &Tolerance) -> Result<Vec<Solution>, IkError> {
        self.chain.check(current)?;
        let target = Target { position: target.position, orientation: None };
        let (cands, n) = self.candidates(&target)?;
        let mut out: Vec<Solution> = Vec::with_capacity(n);
        for (q, branch) in &cands[..n] {
            if let Some(s) = confirm(&self.chain, q, &target, tol, Some(branch)) {
                if !out.iter().any(|o| o.q.iter().zip(&s.q).all(|(a, b)| (a - b).abs() < 1e-9)) {
                    out.push(s);
                }
            }
        }
        if out.is_empty() {
            return Err(limit_error(&self.chain, cands[..n].iter().map(|(q, b)| (q, *b))));
        }
        sort_nearest(&mut out, current);
        Ok(out)
    }

    /// The branch nearest to `current` that is within limits and confirmed by FK: the one
    /// a controller would move to. Cheaper than [`Geometric3Dof::solve_all`] (one FK check).
    pub fn solve_nearest(&self, target: &Target, current: &[f64], tol: &Tolerance) -> Result<Solution, IkError> {
        self.chain.check(current)?;
        let target = Target { position: target.position, orientation: None };
        let (cands, n) = self.candidates(&target)?;
        let dist = |q: &[f64; 3]| q.iter().zip(current).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        let mut order = [(0.0, 0); 4];
        for (k, (q, _)) in cands[..n].iter().enumerate() {
            order[k] = (dist(q), k);
        }
        order[..n].sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, k) in &order[..n] {
            let (q, branch) = &cands[k];
            if let Some(s) = confirm(&self.chain, q, &target, tol, Some(branch)) {
                return Ok(s);
            }
        }
        Err(limit_error(&self.chain, cands[..n].iter().map(|(q, b)| (q, *b))))
    }
}

/// Budget and tolerances of the numerical solver. The budget is counted (iterations and
/// restarts), so that the same target, seed and options give the same answer on any machine
/// and at any load; a time limit only ends a request early, and the error says so.
#[derive(Debug, Clone, Copy)]
pub struct NumericalOptions {
    /// Success tolerances.
    pub tolerance: Tolerance,
    /// Iterations per attempt.
    pub max_iterations: usize,
    /// Random restarts after the seeded attempt.
    pub max_restarts: usize,
    /// A wall-clock limit that ends a request early ([`IkError::TimeLimit`]; TRAC-IK's
    /// timeout, for its benchmark protocol). None (the default): only the counts above bound
    /// it, and results repeat.
    pub time_limit: Option<Duration>,
    /// Seed of the random restarts (runs are repeatable).
    pub seed: u64,
}

impl Default for NumericalOptions {
    /// 20 iterations per attempt and 200 restarts: at most 4,020 descent steps, about 4 ms
    /// for a 6-DOF chain here, what the 5 ms timeout of TRAC-IK's protocol allowed before
    /// (docs/benchmarks.md).
    fn default() -> Self {
        NumericalOptions {
            tolerance: Tolerance::default(),
            max_iterations: 20,
            max_restarts: 200,
            time_limit: None,
            seed: 0x62_72_61_63_6f,
        }
    }
}

/// Damped-least-squares IK for any chain. Holds its work buffers: reuse it.
pub struct Numerical {
    chain: Chain,
    jac: Matrix6xX<f64>,
    rng: rand::rngs::StdRng,
}

impl std::fmt::Debug for Numerical {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Numerical").finish_non_exhaustive()
    }
}

impl Numerical {
    /// A solver for `chain`.
    pub fn new(chain: &Chain) -> Self {
        Numerical { chain: chain.clone(), jac: Matrix6xX::zeros(chain.dof()), rng: rand::rngs::StdRng::seed_from_u64(0) }
    }

    /// The chain it solves.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    fn error(&self, q: &[f64], target: &Target) -> (Vector6<f64>, f64, f64) {
        let pose = self.chain.fk_unchecked(q);
        let dp = target.position - pose.translation.vector;
        let dr = target.orientation.map_or(Vector3::zeros(), |r| (r * pose.rotation.inverse()).scaled_axis());
        (Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z), dp.norm(), dr.norm())
    }

    /// One Levenberg–Marquardt descent from `q`; returns the end point and its errors.
    fn descend(&mut self, mut q: Vec<f64>, target: &Target, opts: &NumericalOptions, iterations: &mut usize) -> (Vec<f64>, f64, f64) {
        let rows = if target.orientation.is_some() { 6 } else { 3 };
        let (mut e, mut pe, mut re) = self.error(&q, target);
        let mut lambda = 1e-3;
        let mut trial = q.clone();
        for _ in 0..opts.max_iterations {
            *iterations += 1;
            if pe <= opts.tolerance.position * 0.1 && re <= opts.tolerance.rotation * 0.1 {
                break;
            }
            self.chain.jacobian_into(&q, &mut self.jac);
            let j = &self.jac;
            // (J Jᵀ + λ² I) y = e on the active rows, then Δq = Jᵀ y.
            let mut a = Matrix6::identity();
            for r in 0..rows {
                for c in 0..rows {
                    a[(r, c)] = j.row(r).dot(&j.row(c)) + if r == c { lambda * lambda } else { 0.0 };
                }
            }
            let y = match a.fixed_view::<6, 6>(0, 0).into_owned().cholesky() {
                Some(ch) => {
                    let mut rhs = e;
                    if rows == 3 {
                        rhs.fixed_rows_mut::<3>(3).fill(0.0);
                    }
                    ch.solve(&rhs)
                }
                None => break,
            };
            for (k, joint) in self.chain.joints().iter().enumerate() {
                let dq: f64 = (0..rows).map(|r| j[(r, k)] * y[r]).sum();
                trial[k] = (q[k] + dq).clamp(joint.lower, joint.upper);
            }
            let (e2, pe2, re2) = self.error(&trial, target);
            if pe2 + re2 < pe + re {
                std::mem::swap(&mut q, &mut trial);
                (e, pe, re) = (e2, pe2, re2);
                lambda = (lambda * 0.5).max(1e-9);
            } else {
                lambda *= 4.0;
                if lambda > 1e3 {
                    break;
                }
            }
        }
        (q, pe, re)
    }

    fn random_q(&mut self) -> Vec<f64> {
        let rng = &mut self.rng;
        self.chain
            .joints()
            .iter()
            .map(|j| {
                let (lo, hi) = if j.lower.is_finite() && j.upper.is_finite() {
                    (j.lower, j.upper)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                };
                rng.random_range(lo..=hi)
            })
            .collect()
    }

    /// The solution from `current` (as [`Numerical::solve`]) and, for a redundant arm or a
    /// position-only target, the distinct ones that random restarts find: up to 8, all
    /// confirmed by FK, in the order found. Restarts share `opts`' budget.
    pub fn solve_many(&mut self, target: &Target, current: &[f64], opts: &NumericalOptions) -> Result<Vec<Solution>, IkError> {
        let first = self.solve(target, current, opts)?;
        let redundant = self.chain.dof() > if target.orientation.is_some() { 6 } else { 3 };
        let mut out = vec![first];
        if !redundant {
            return Ok(out);
        }
        let start = Instant::now();
        let mut iterations = 0;
        for attempt in 0..opts.max_restarts.min(32) {
            if out.len() >= 8 || opts.time_limit.is_some_and(|t| start.elapsed() >= t) {
                break;
            }
            let q0 = self.random_q();
            let (q, _, _) = self.descend(q0, target, opts, &mut iterations);
            if let Some(s) = confirm(&self.chain, &q, target, &opts.tolerance, None) {
                if out.iter().all(|o| o.q.iter().zip(&s.q).any(|(a, b)| (a - b).abs() > 0.1)) {
                    out.push(Solution { restarts: attempt + 1, iterations, ..s });
                }
            }
        }
        Ok(out)
    }

    /// Solves from `seed` (usually the current joints), then from random seeds. The
    /// solution is confirmed by FK and inside the limits.
    pub fn solve(&mut self, target: &Target, seed: &[f64], opts: &NumericalOptions) -> Result<Solution, IkError> {
        self.chain.check(seed)?;
        if !target.position.iter().all(|v| v.is_finite()) {
            return Err(KinematicsError::NotFinite { joint: "target position".into(), value: f64::NAN }.into());
        }
        let start = Instant::now();
        self.rng = rand::rngs::StdRng::seed_from_u64(opts.seed);
        let mut q0: Vec<f64> = seed.iter().zip(self.chain.joints()).map(|(v, j)| v.clamp(j.lower, j.upper)).collect();
        let (mut best_pe, mut best_re) = (f64::INFINITY, f64::INFINITY);
        let mut attempt = 0;
        let mut iterations = 0;
        loop {
            let (q, pe, re) = self.descend(q0, target, opts, &mut iterations);
            if let Some(s) = confirm(&self.chain, &q, target, &opts.tolerance, None) {
                return Ok(Solution { restarts: attempt, iterations, ..s });
            }
            if pe + re < best_pe + best_re {
                (best_pe, best_re) = (pe, re);
            }
            if let Some(limit) = opts.time_limit.filter(|t| start.elapsed() >= *t) {
                return Err(IkError::TimeLimit {
                    limit_ms: limit.as_secs_f64() * 1e3,
                    restarts: attempt,
                    iterations,
                    best_position_error: best_pe,
                    best_rotation_error: best_re,
                });
            }
            if attempt == opts.max_restarts {
                return Err(IkError::Exhausted {
                    restarts: attempt,
                    iterations,
                    best_position_error: best_pe,
                    best_rotation_error: best_re,
                });
            }
            q0 = self.random_q();
            attempt += 1;
        }
    }
}

/// The motion from `current` to `q`, as [`Solver::solve_all`] orders solutions: the time a
/// move takes when every joint runs at its URDF velocity limit `vᵢ` (rad/s; 1 where there is
/// none), `max |Δqᵢ| / vᵢ`, plus 1e-3 of `Σ |Δqᵢ| / vᵢ` to break ties. The weights are the
/// `1/vᵢ`: a slow base turn counts for more than a quick wrist turn, and one joint swinging a
/// full half turn is never "near" because the others stay still.
pub fn motion(chain: &Chain, current: &[f64], q: &[f64]) -> f64 {
    let times = chain.motion_weights().iter().zip(q.iter().zip(current)).map(|(w, (a, b))| ((a - b) * w).abs());
    // The slowest joint sets the move's time; the sum (1e-3 of it) breaks ties.
    let (longest, sum) = times.fold((0.0f64, 0.0), |(m, s), t| (m.max(t), s + t));
    longest + 1e-3 * sum
}

/// The IK solver a chain takes, chosen from its geometry: the geometric 3-DOF solver, the
/// 6-DOF closed form ([`crate::ik6`]), or the numerical one for anything else.
#[derive(Debug)]
pub enum Solver {
    /// Yaw–pitch–pitch 3-DOF arms.
    Geometric3Dof(Box<Geometric3Dof>),
    /// 6-DOF arms with a spherical wrist or three parallel axes.
    Closed6(Box<crate::ik6::Closed6>),
    /// Any chain.
    Numerical(Box<Numerical>),
}

impl Solver {
    /// The closed form that fits, else the numerical solver.
    pub fn for_chain(chain: &Chain) -> Solver {
        if let Ok(g) = Geometric3Dof::new(chain) {
            return Solver::Geometric3Dof(Box::new(g));
        }
        if let Ok(c) = crate::ik6::Closed6::new(chain) {
            return Solver::Closed6(Box::new(c));
        }
        Solver::Numerical(Box::new(Numerical::new(chain)))
    }

    /// In words: which solver, and for a closed form which family.
    pub fn describe(&self) -> String {
        match self {
            Solver::Geometric3Dof(_) => "geometric (yaw-pitch-pitch, every branch)".into(),
            Solver::Closed6(c) => format!("closed form, {}: every branch", c.family().describe()),
            Solver::Numerical(_) => "numerical (damped least squares from the current joints, random restarts)".into(),
        }
    }

    /// A short name: `geometric`, `closed_form` or `numerical`.
    pub fn name(&self) -> &'static str {
        match self {
            Solver::Geometric3Dof(_) => "geometric",
            Solver::Closed6(_) => "closed_form",
            Solver::Numerical(_) => "numerical",
        }
    }

    /// The chain it solves.
    pub fn chain(&self) -> &Chain {
        match self {
            Solver::Geometric3Dof(g) => g.chain(),
            Solver::Closed6(c) => c.chain(),
            Solver::Numerical(n) => n.chain(),
        }
    }

    /// Every solution it finds, each wrapped to the equivalent angles nearest `current`
    /// ([`wrap_nearest`]), confirmed by FK, and ordered by the [`motion`] from `current`:
    /// the first is the one to execute.
    ///
    /// - 3 DOF: every branch (orientation ignored).
    /// - 6 DOF closed form: every branch of the pose; for a position only, every branch
    ///   that keeps the current orientation, and the numerical solver's descent from the
    ///   current joints (the orientation changing as little as the descent needs); when no
    ///   branch keeps it, the numerical solver with restarts.
    /// - Numerical: the solution from the current joints, and for redundant arms the
    ///   distinct ones other restarts find (up to `opts`' budget).
    ///
    /// ```
    /// use braco_kinematics::{ik, Chain};
    /// let robot = braco_robot::Robot::builtin("arm_model").unwrap();
    /// let chain = Chain::new(&robot, None).unwrap();
    /// let target = ik::Target::pose(&chain.fk(&[0.5, 0.3, -0.6]).unwrap());
    /// let mut solver = ik::Solver::for_chain(&chain);
    /// let solutions = solver.solve_all(&target, &[0.0; 3], &ik::NumericalOptions::default()).unwrap();
    /// // Every answer is confirmed by FK; the nearest motion comes first.
    /// for s in &solutions {
    ///     let tip = chain.fk(&s.q).unwrap();
    ///     assert!((tip.translation.vector - target.position).norm() < 1e-5);
    /// }
    /// assert!(solutions.iter().any(|s| s.q.iter().zip([0.5, 0.3, -0.6]).all(|(a, b)| (a - b).abs() < 1e-6)));
    /// ```
    pub fn solve_all(&mut self, target: &Target, current: &[f64], opts: &NumericalOptions) -> Result<Vec<Solution>, IkError> {
        self.chain().check(current)?;
        let mut out = match self {
            Solver::Geometric3Dof(g) => g.solve_all(target, current, &opts.tolerance)?,
            Solver::Closed6(c) => closed_form(c, target, current, opts)?,
            Solver::Numerical(n) => n.solve_many(target, current, opts)?,
        };
        let chain = self.chain();
        if !matches!(self, Solver::Closed6(_)) {
            // The closed form's answers come wrapped (before their FK check).
            for s in &mut out {
                wrap_all(chain, &mut s.q, current);
            }
        }
        for s in &mut out {
            s.motion = motion(chain, current, &s.q);
        }
        out.sort_by(|a, b| a.motion.total_cmp(&b.motion));
        dedup(&mut out, chain);
        Ok(out)
    }
}

/// [`Solver::solve_all`] for the 6-DOF closed form: every branch of the pose, each wrapped
/// before its FK check; for a position only, see there.
fn closed_form(c: &crate::ik6::Closed6, target: &Target, current: &[f64], opts: &NumericalOptions) -> Result<Vec<Solution>, IkError> {
    // A position only leaves the orientation free: the current one, and the current
    // one turned about the root's z by the change of bearing to the target (what a
    // turn of the base alone would do), are tried.
    let orientations: SmallVec<[UnitQuaternion<f64>; 2]> = match target.orientation {
        Some(r) => smallvec::smallvec![r],
        None => {
            let now = c.chain().fk_unchecked(current);
            let bearing = |p: &Vector3<f64>| p.y.atan2(p.x);
            let turn = bearing(&target.position) - bearing(&now.translation.vector);
            smallvec::smallvec![now.rotation, UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn) * now.rotation]
        }
    };
    let mut found = Vec::with_capacity(8 * orientations.len());
    let mut first_error = None;
    for rotation in orientations {
        if let Err(e) = c.solve_into(&Isometry3::from_parts(target.position.into(), rotation), current, &opts.tolerance, &mut found) {
            first_error = first_error.or(Some(e));
        }
    }
    let closed = match (found.is_empty(), first_error) {
        (true, Some(e)) => Err(e),
        _ => Ok(found),
    };
    // A position only: the orientation is free, and the descent from the current
    // joints (no restart) often needs less motion than keeping the orientation.
    // Wrapped as the branches are.
    let numerical = |opts: &NumericalOptions| {
        Numerical::new(c.chain()).solve(target, current, opts).map(|mut s| {
            wrap_all(c.chain(), &mut s.q, current);
            s
        })
    };
    let local = || numerical(&NumericalOptions { max_restarts: 0, ..*opts });
    match (closed, target.orientation) {
        (Ok(mut s), None) => {
            s.extend(local());
            Ok(s)
        }
        (Ok(s), Some(_)) => Ok(s),
        (Err(e), Some(_)) => Err(e),
        (Err(_), None) => Ok(vec![local().or_else(|_| numerical(opts))?]),
    }
}

/// Each joint of `q` wrapped nearest `current` ([`wrap_joint`]).
fn wrap_all(chain: &Chain, q: &mut [f64], current: &[f64]) {
    for ((j, v), c) in chain.joints().iter().zip(q).zip(current) {
        *v = wrap_joint(j, *v, *c);
    }
}

/// A revolute joint's value wrapped nearest `current` ([`wrap_nearest`]); a prismatic one as it is.
fn wrap_joint(j: &crate::ChainJoint, v: f64, current: f64) -> f64 {
    if j.kind == crate::ChainJointKind::Revolute {
        wrap_nearest(v, current, j.lower, j.upper)
    } else {
        v
    }
}

/// Removes solutions within 1e-6 rad (or m) of an earlier one, in place, from a list
/// ordered by [`Solution::motion`]: two such solutions' motions differ by at most 1e-6 of
/// the weights' max plus 1e-3 of their sum ([`motion`]), so each is compared only with the
/// earlier ones that near.
fn dedup(out: &mut Vec<Solution>, chain: &Chain) {
    const SAME: f64 = 1e-6;
    let w = chain.motion_weights();
    let near = SAME * (w.iter().fold(0.0f64, |m, &v| m.max(v)) + 1e-3 * w.iter().sum::<f64>()) * (1.0 + 1e-9) + 1e-12;
    let mut kept = 0;
    for k in 0..out.len() {
        let (before, rest) = out.split_at(k);
        let s = &rest[0];
        let repeat = before[..kept]
            .iter()
            .rev()
            .take_while(|e| s.motion - e.motion <= near)
            .any(|e| e.q.iter().zip(&s.q).all(|(a, b)| (a - b).abs() < SAME));
        if !repeat {
            if kept != k {
                out.swap(kept, k);
            }
            kept += 1;
        }
    }
    out.truncate(kept);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vector_atan2_agrees_with_libm_on_every_quadrant_axis_and_tiny_value() {
        let values = [0.0, -0.0, 1e-300, -1e-300, 1e-9, -1e-9, 0.3, -0.3, 1.0, -1.0, 2.4142, -2.4142, 7.0, -7.0, 1e12, -1e12];
        let mut worst = 0.0f64;
        for &y in &values {
            for xs in values.chunks(8) {
                let z: [C; 8] = std::array::from_fn(|k| (xs[k], y));
                for (got, (x, y)) in args8(&z).into_iter().zip(z) {
                    let want = y.atan2(x);
                    let err = (got - want).abs();
                    assert!(err <= 4.0 * f64::EPSILON * want.abs().max(1e-300), "atan2({y}, {x}): {got} against libm's {want}");
                    worst = worst.max(err);
                }
            }
        }
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for _ in 0..10_000 {
            let z: [C; 8] = std::array::from_fn(|_| (rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0)));
            for (got, (x, y)) in args8(&z).into_iter().zip(z) {
                worst = worst.max((got - y.atan2(x)).abs());
            }
        }
        assert!(worst < 1e-15, "largest difference from libm: {worst} rad");
    }

    #[test]
    fn an_answer_within_a_micro_radian_of_one_needing_less_motion_is_given_once() {
        let chain = Chain::new(&braco_robot::Robot::builtin("ur5").expect("built in"), None).expect("a chain");
        let current = [0.0; 6];
        let at = |q: [f64; 6]| Solution { q: Joints::from_slice(&q), motion: motion(&chain, &current, &q), ..Solution::default() };
        let near = [0.1, -0.2, 0.3, 0.0, 0.5, 0.0];
        let mut nudged = near;
        nudged[5] += 5e-7;
        let mut between = near;
        between[0] += 2e-7; // same motion band, 2e-7 off: also a repeat
        let far = [1.0, -0.2, 0.3, 0.0, 0.5, 0.0];
        let mut out = vec![at(far), at(nudged), at(between), at(near), at([0.1, -0.2, 0.3, 0.0, 0.5, 3e-6])];
        out.sort_by(|a, b| a.motion.total_cmp(&b.motion));
        dedup(&mut out, &chain);
        let kept: Vec<[f64; 6]> = out.iter().map(|s| std::array::from_fn(|j| s.q[j])).collect();
        assert_eq!(kept, [near, [0.1, -0.2, 0.3, 0.0, 0.5, 3e-6], far], "nearest first, each pose once");
    }
}
