//! Eight configurations at once, one per SIMD lane (`wide::f64x8`, a structure of arrays):
//! the arm placed (every link's pose, every sphere's centre) for eight configurations in one
//! pass over its joints, as VAMP places and checks its spheres (Thomason, Kingston and
//! Kavraki, "Motions in Microseconds via Vectorized Sampling-Based Planning", ICRA 2024). The
//! checker tests the spheres in the lanes ([`crate::Checker`]'s motion check, eight
//! stretches' middles at a time); a lane whose spheres touch something is confirmed on its
//! own, on the links' geometry, by the one-configuration check.
//!
//! Eight lanes of f64, whatever the CPU: one AVX-512 register where the build enables it
//! (`-C target-cpu=native` on a CPU that has it), two AVX2 halves (or four SSE2 quarters)
//! where not. VAMP's eight lanes are f32; f64 keeps the checker's bounds free of a rounding
//! margin. The width is not chosen per machine, because the lanes decide how a motion is cut
//! into stretches: no machine cuts it otherwise (a build with FMA may still round a sine
//! differently in its last bit). The MotionBenchMaker bench measured eight lanes against four
//! (docs/benchmarks.md).
//!
//! Written here, as braco's closed-form IK writes its lanes (`braco_kinematics`' `lanes`):
//! `wide` gives the lane types, and no kept-up Rust library places a joint tree in them.

use nalgebra::{Isometry3, Matrix3, Vector3};
use wide::f64x8;

/// The lane type: eight f64 configurations.
pub(crate) type L = f64x8;
/// Configurations per pass.
pub(crate) const LANES: usize = 8;
/// Every lane's bit in a mask's [`f64x8::to_bitmask`].
pub(crate) const ALL: u32 = (1 << LANES) - 1;

/// A 3-vector per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LaneVector {
    pub x: L,
    pub y: L,
    pub z: L,
}

impl LaneVector {
    pub(crate) const ZERO: LaneVector = LaneVector { x: L::ZERO, y: L::ZERO, z: L::ZERO };

    #[inline(always)]
    pub(crate) fn sub(&self, v: &Vector3<f64>) -> LaneVector {
        LaneVector { x: self.x - v.x, y: self.y - v.y, z: self.z - v.z }
    }

    #[inline(always)]
    pub(crate) fn minus(&self, o: &LaneVector) -> LaneVector {
        LaneVector { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }

    #[inline(always)]
    pub(crate) fn dot(&self, v: &Vector3<f64>) -> L {
        self.x * v.x + self.y * v.y + self.z * v.z
    }

    #[inline(always)]
    pub(crate) fn norm_squared(&self) -> L {
        self.x * self.x + self.y * self.y + self.z * self.z
    }

    /// `m · self + t`, a constant transform applied in every lane.
    #[inline(always)]
    pub(crate) fn transformed(&self, m: &Fixed) -> LaneVector {
        let r = &m.r;
        LaneVector {
            x: self.x * r[(0, 0)] + self.y * r[(0, 1)] + self.z * r[(0, 2)] + m.t.x,
            y: self.x * r[(1, 0)] + self.y * r[(1, 1)] + self.z * r[(1, 2)] + m.t.y,
            z: self.x * r[(2, 0)] + self.y * r[(2, 1)] + self.z * r[(2, 2)] + m.t.z,
        }
    }

    /// Lane `k`.
    #[cfg(test)]
    pub(crate) fn lane(&self, k: usize) -> Vector3<f64> {
        Vector3::new(self.x.to_array()[k], self.y.to_array()[k], self.z.to_array()[k])
    }
}

/// Bit k set where lane k of `a` is less than `b`'s.
#[inline(always)]
pub(crate) fn less(a: L, b: L) -> u32 {
    a.simd_lt(b).to_bitmask()
}

/// A constant rigid transform as a rotation matrix and a translation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fixed {
    pub r: Matrix3<f64>,
    pub t: Vector3<f64>,
    /// What the rotation leaves out: most joint origins turn about none of their axes or one.
    turn: Turn,
}

/// The shape of a [`Fixed`]'s rotation matrix, as its exact zeros and ones say.
#[derive(Debug, Clone, Copy)]
enum Turn {
    /// The identity.
    None,
    /// About the frame's own axis `i`: row and column `i` are zero but for their common entry
    /// (an origin's roll, pitch or yaw alone).
    About(usize),
    Any,
}

impl From<&Isometry3<f64>> for Fixed {
    fn from(iso: &Isometry3<f64>) -> Fixed {
        let r = iso.rotation.to_rotation_matrix().into_inner();
        let unit = |i: usize| (0..3).all(|k| k == i || (r[(i, k)] == 0.0 && r[(k, i)] == 0.0));
        let turn = if r == Matrix3::identity() { Turn::None } else { (0..3).find(|&i| unit(i)).map_or(Turn::Any, Turn::About) };
        Fixed { r, t: iso.translation.vector, turn }
    }
}

/// A joint axis: one of the frame's own (most arms' joints turn about one), or any unit vector.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Axis {
    /// Column `i` of the frame, `sign` ±1.
    Own {
        i: usize,
        sign: f64,
    },
    Any(Vector3<f64>),
}

impl Axis {
    pub(crate) fn new(axis: &Vector3<f64>) -> Axis {
        for i in 0..3 {
            let (a, b) = ((i + 1) % 3, (i + 2) % 3);
            if axis[a] == 0.0 && axis[b] == 0.0 && axis[i].abs() == 1.0 {
                return Axis::Own { i, sign: axis[i] };
            }
        }
        Axis::Any(*axis)
    }
}

/// A pose per lane: `r[row][col]` and `t`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LanePose {
    pub r: [[L; 3]; 3],
    pub t: LaneVector,
}

impl LanePose {
    pub(crate) fn identity() -> LanePose {
        let (o, z) = (L::ONE, L::ZERO);
        LanePose { r: [[o, z, z], [z, o, z], [z, z, o]], t: LaneVector::ZERO }
    }

    /// `out = self · m`. The terms of `m`'s exact zeros are left out (the same sums: a
    /// product with a zero adds nothing), as are those of its translation's. Written in place,
    /// as [`LanePose::turn`] and [`LanePose::slide`] are: a pose is 12 lane values, and moving
    /// one by value costs a copy.
    #[inline(always)]
    pub(crate) fn then_into(&self, m: &Fixed, out: &mut LanePose) {
        match m.turn {
            Turn::None => {
                for (out, row) in out.r.iter_mut().zip(&self.r) {
                    for (x, y) in out.iter_mut().zip(row) {
                        *x = *y;
                    }
                }
            }
            Turn::About(i) => {
                // Column i keeps its direction; the two across it turn into each other.
                let (a, b) = ((i + 1) % 3, (i + 2) % 3);
                for (out, row) in out.r.iter_mut().zip(&self.r) {
                    out[i] = row[i] * m.r[(i, i)];
                    out[a] = row[a] * m.r[(a, a)] + row[b] * m.r[(b, a)];
                    out[b] = row[a] * m.r[(a, b)] + row[b] * m.r[(b, b)];
                }
            }
            Turn::Any => {
                for (out, row) in out.r.iter_mut().zip(&self.r) {
                    for (j, x) in out.iter_mut().enumerate() {
                        *x = row[0] * m.r[(0, j)] + row[1] * m.r[(1, j)] + row[2] * m.r[(2, j)];
                    }
                }
            }
        }
        let mut d = LaneVector::ZERO;
        for k in (0..3).filter(|&k| m.t[k] != 0.0) {
            d.x += self.r[0][k] * m.t[k];
            d.y += self.r[1][k] * m.t[k];
            d.z += self.r[2][k] * m.t[k];
        }
        out.t = LaneVector { x: d.x + self.t.x, y: d.y + self.t.y, z: d.z + self.t.z };
    }

    /// `self ← self · R(axis, θ)`, given cos θ and sin θ per lane.
    #[inline(always)]
    pub(crate) fn turn(&mut self, axis: &Axis, c: L, s: L) {
        match *axis {
            Axis::Own { i, sign } => {
                // The two columns across the axis turn into each other.
                let (a, b) = ((i + 1) % 3, (i + 2) % 3);
                let s = s * sign;
                for row in self.r.iter_mut() {
                    let (ca, cb) = (row[a], row[b]);
                    row[a] = ca * c + cb * s;
                    row[b] = cb * c - ca * s;
                }
            }
            Axis::Any(k) => {
                // Rodrigues: R = c I + s [k]x + (1 − c) k kᵀ.
                let v = L::ONE - c;
                let m = [
                    [c + v * (k.x * k.x), v * (k.x * k.y) - s * k.z, v * (k.x * k.z) + s * k.y],
                    [v * (k.y * k.x) + s * k.z, c + v * (k.y * k.y), v * (k.y * k.z) - s * k.x],
                    [v * (k.z * k.x) - s * k.y, v * (k.z * k.y) + s * k.x, c + v * (k.z * k.z)],
                ];
                for row in self.r.iter_mut() {
                    let was = *row;
                    for (col, x) in row.iter_mut().enumerate() {
                        *x = was[0] * m[0][col] + was[1] * m[1][col] + was[2] * m[2][col];
                    }
                }
            }
        }
    }

    /// `self ← self · translation(axis · d)`.
    #[inline(always)]
    pub(crate) fn slide(&mut self, axis: &Vector3<f64>, d: L) {
        let along = |row: usize| (self.r[row][0] * axis.x + self.r[row][1] * axis.y + self.r[row][2] * axis.z) * d;
        self.t = LaneVector { x: self.t.x + along(0), y: self.t.y + along(1), z: self.t.z + along(2) };
    }

    /// A point of the frame, in the lanes' parent frame.
    #[inline(always)]
    pub(crate) fn apply(&self, p: &Vector3<f64>) -> LaneVector {
        let row = |i: usize| self.r[i][0] * p.x + self.r[i][1] * p.y + self.r[i][2] * p.z;
        LaneVector { x: row(0) + self.t.x, y: row(1) + self.t.y, z: row(2) + self.t.z }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Translation3, UnitQuaternion};

    /// Every lane of a chain of turns, slides and constant transforms lands where nalgebra's
    /// isometries put it: for an origin that turns about none of its axes, about one (a roll,
    /// a pitch, a yaw alone), or about any.
    #[test]
    fn a_pose_in_lanes_is_the_pose_of_each_configuration() {
        let origins = [
            (Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, 0.2, -0.5)), "any"),
            (Isometry3::translation(0.0, 0.0, 0.333), "none"),
            (Isometry3::from_parts(Translation3::new(0.0, -0.316, 0.0), UnitQuaternion::from_euler_angles(1.2, 0.0, 0.0)), "about 0"),
            (Isometry3::from_parts(Translation3::new(0.0825, 0.0, 0.0), UnitQuaternion::from_euler_angles(0.0, -0.7, 0.0)), "about 1"),
            (Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), UnitQuaternion::from_euler_angles(0.0, 0.0, 2.1)), "about 2"),
        ];
        let axes = [Vector3::x(), -Vector3::y(), Vector3::z(), Vector3::new(0.6, 0.0, 0.8)];
        // One angle per lane, from −3 to 3 rad.
        let angles: [f64; LANES] = std::array::from_fn(|k| -3.0 + 6.0 * k as f64 / (LANES - 1) as f64);
        let point = Vector3::new(0.05, 0.07, -0.4);
        for (origin, kind) in origins {
            let fixed = Fixed::from(&origin);
            let seen = match fixed.turn {
                Turn::None => "none".to_string(),
                Turn::About(i) => format!("about {i}"),
                Turn::Any => "any".to_string(),
            };
            assert_eq!(seen, kind, "{origin:?}");
            for axis in axes {
                let theta = L::from(angles);
                let (s, c) = theta.sin_cos();
                // Twice the origin: once from the identity, once from a turned pose.
                let (mut once, mut twice) = (LanePose::identity(), LanePose::identity());
                LanePose::identity().then_into(&fixed, &mut once);
                once.turn(&Axis::new(&axis), c, s);
                once.slide(&axis, theta * 0.1);
                once.then_into(&fixed, &mut twice);
                let lanes = twice.apply(&point);
                for (k, a) in angles.iter().enumerate() {
                    let unit = nalgebra::Unit::new_normalize(axis);
                    let iso = origin * UnitQuaternion::from_axis_angle(&unit, *a) * Translation3::from(axis * (a * 0.1)) * origin;
                    let want = (iso * Point3::from(point)).coords;
                    assert!((lanes.lane(k) - want).norm() < 1e-12, "{kind}, axis {axis:?} lane {k}: {:?} vs {want:?}", lanes.lane(k));
                }
            }
        }
    }
}
