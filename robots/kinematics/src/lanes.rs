//! Vectors and angles in SIMD lanes, one IK candidate per lane (a structure of arrays):
//! what lets the closed form ([`crate::ik6`]) work out all its branches at once instead of
//! one by one.
//!
//! Written here, in a dozen small operations. `ultraviolet` has such "wide" vectors
//! (`DVec3x4` for f64), but it is built on `wide` 0.7, so its lanes do not mix with the ones
//! braco's FK check and `atan2` use (`wide` 1). Its eight-lane f64 vector (`DVec3x8`) needs
//! nightly Rust, and it turns by rotors, where the subproblems here turn by a cosine–sine
//! pair about an axis.
//!
//! The axes and points of an arm are the same in every lane ([`nalgebra::Vector3`]); the
//! angles and the vectors they move differ ([`V3`], [`Turn`]). A turn of a fixed vector
//! about a fixed axis is precomputed once per arm ([`Fixed`]), so that it costs two
//! products per component.

use std::ops::{Add, BitAnd, Div, Mul, Neg, Sub};

use nalgebra::{Matrix3, Vector3};

/// A `wide` vector of f64 lanes.
pub(crate) trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + BitAnd<Output = Self>
    + Mul<f64, Output = Self>
    + Neg<Output = Self>
    + From<f64>
{
    /// Every lane's bit: what [`Lane::bits`] gives for a mask set in every lane.
    const FULL: u32;
    fn sqrt(self) -> Self;
    /// A mask: all ones in the lanes where `self < o`, zeros elsewhere.
    fn lt(self, o: Self) -> Self;
    /// A mask: where `self >= o` (not where either is NaN).
    fn ge(self, o: Self) -> Self;
    /// `a` in the lanes the mask `self` is set, `b` elsewhere.
    fn pick(self, a: Self, b: Self) -> Self;
    /// Bit k set where lane k of the mask `self` is.
    fn bits(self) -> u32;
}

macro_rules! lane {
    ($t:ty, $n:expr) => {
        impl Lane for $t {
            const FULL: u32 = (1 << $n) - 1;
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn lt(self, o: Self) -> Self {
                self.simd_lt(o)
            }
            #[inline(always)]
            fn ge(self, o: Self) -> Self {
                self.simd_ge(o)
            }
            #[inline(always)]
            fn pick(self, a: Self, b: Self) -> Self {
                self.select(a, b)
            }
            #[inline(always)]
            fn bits(self) -> u32 {
                self.to_bitmask()
            }
        }
    };
}
lane!(wide::f64x2, 2);
lane!(wide::f64x4, 4);
lane!(wide::f64x8, 8);

/// A 3-vector per lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct V3<L> {
    pub x: L,
    pub y: L,
    pub z: L,
}

impl<L: Lane> V3<L> {
    /// The same vector in every lane.
    #[inline(always)]
    pub(crate) fn splat(v: &Vector3<f64>) -> Self {
        V3 { x: v.x.into(), y: v.y.into(), z: v.z.into() }
    }

    #[inline(always)]
    pub(crate) fn scale(&self, k: L) -> Self {
        V3 { x: self.x * k, y: self.y * k, z: self.z * k }
    }

    #[inline(always)]
    pub(crate) fn dot(&self, o: &Self) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `self · v`, `v` the same in every lane.
    #[inline(always)]
    pub(crate) fn dot_c(&self, v: &Vector3<f64>) -> L {
        self.x * v.x + self.y * v.y + self.z * v.z
    }

    /// `w × self`, `w` the same in every lane.
    #[inline(always)]
    pub(crate) fn crossed_by(&self, w: &Vector3<f64>) -> Self {
        V3 { x: self.z * w.y - self.y * w.z, y: self.x * w.z - self.z * w.x, z: self.y * w.x - self.x * w.y }
    }

    /// `self + w k`, `w` the same in every lane.
    #[inline(always)]
    pub(crate) fn plus_c(&self, w: &Vector3<f64>, k: L) -> Self {
        V3 { x: self.x + k * w.x, y: self.y + k * w.y, z: self.z + k * w.z }
    }

    /// `self + v`, `v` the same in every lane.
    #[inline(always)]
    pub(crate) fn offset(&self, v: &Vector3<f64>) -> Self {
        V3 { x: self.x + L::from(v.x), y: self.y + L::from(v.y), z: self.z + L::from(v.z) }
    }

    /// `m self`.
    #[inline(always)]
    pub(crate) fn rotated(&self, m: &Matrix3<f64>) -> Self {
        let row = |i: usize| self.x * m[(i, 0)] + self.y * m[(i, 1)] + self.z * m[(i, 2)];
        V3 { x: row(0), y: row(1), z: row(2) }
    }

    /// The part across the unit `w`: `self − w (w · self)`.
    #[inline(always)]
    pub(crate) fn across(&self, w: &Vector3<f64>) -> Self {
        self.plus_c(w, -self.dot_c(w))
    }

    /// Turned by `t` about the unit axis `w` (Rodrigues).
    #[inline(always)]
    pub(crate) fn spun(&self, w: &Vector3<f64>, t: Turn<L>) -> Self {
        let along = self.dot_c(w) * (L::from(1.0) - t.c);
        let c = self.crossed_by(w);
        V3 { x: self.x * t.c + c.x * t.s, y: self.y * t.c + c.y * t.s, z: self.z * t.c + c.z * t.s }.plus_c(w, along)
    }
}

impl<L: Lane> Add for V3<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<L: Lane> Neg for V3<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        V3 { x: -self.x, y: -self.y, z: -self.z }
    }
}

impl<L: Lane> Sub for V3<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

/// An angle per lane, by its cosine and sine.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Turn<L> {
    pub c: L,
    pub s: L,
}

impl<L: Lane> Turn<L> {
    /// The bearing of (x, y) off the origin (NaN where both are 0).
    #[inline(always)]
    pub(crate) fn of(x: L, y: L) -> Self {
        let k = L::from(1.0) / (x * x + y * y).sqrt();
        Turn { c: x * k, s: y * k }
    }

    #[inline(always)]
    pub(crate) fn inv(self) -> Self {
        Turn { c: self.c, s: -self.s }
    }

    /// The sum of two angles.
    #[inline(always)]
    pub(crate) fn plus(self, o: Self) -> Self {
        Turn { c: self.c * o.c - self.s * o.s, s: self.c * o.s + self.s * o.c }
    }

    /// The angle times ±1.
    #[inline(always)]
    pub(crate) fn signed(self, sign: f64) -> Self {
        Turn { c: self.c, s: self.s * sign }
    }
}

/// A vector fixed in a link turned about a fixed axis: `rot(w, t) v = along + a cos t + b sin t`
/// with `along = w (w·v)`, `a = v − along`, `b = w × v`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fixed {
    along: Vector3<f64>,
    a: Vector3<f64>,
    b: Vector3<f64>,
}

impl Fixed {
    pub(crate) fn new(w: &Vector3<f64>, v: &Vector3<f64>) -> Fixed {
        let along = w * w.dot(v);
        Fixed { along, a: v - along, b: w.cross(v) }
    }

    /// The vector turned by `t` in each lane.
    #[inline(always)]
    pub(crate) fn at<L: Lane>(&self, t: Turn<L>) -> V3<L> {
        let comp = |i: usize| L::from(self.along[i]) + t.c * self.a[i] + t.s * self.b[i];
        V3 { x: comp(0), y: comp(1), z: comp(2) }
    }
}

/// Eight lanes from two sets of four: `lo`'s then `hi`'s.
#[inline(always)]
pub(crate) fn join(lo: wide::f64x4, hi: wide::f64x4) -> wide::f64x8 {
    let (a, b) = (lo.to_array(), hi.to_array());
    wide::f64x8::from([a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]])
}

impl V3<wide::f64x4> {
    /// The four lanes twice over: lanes k and k + 4 of the result are lane k.
    #[inline(always)]
    pub(crate) fn twice(&self) -> V3<wide::f64x8> {
        V3 { x: join(self.x, self.x), y: join(self.y, self.y), z: join(self.z, self.z) }
    }
}

impl Turn<wide::f64x4> {
    /// `self`'s lanes, then `hi`'s.
    #[inline(always)]
    pub(crate) fn join(&self, hi: &Self) -> Turn<wide::f64x8> {
        Turn { c: join(self.c, hi.c), s: join(self.s, hi.s) }
    }
}
