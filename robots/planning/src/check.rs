//! Is the arm free at a configuration, and along a straight motion? The spheres of a
//! [`CollisionModel`] against a [`Scene`]'s obstacles and against each other.

use std::sync::Arc;

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::PointQuery;

pub use crate::contact::Contact;
use crate::{
    geometry as exact,
    lanes::{self, less, Fixed, LaneVector, L, LANES},
    model::{CollisionModel, LaneScratch, Levers, MotionLevers, PairLevers, Scratch},
    scene::{Scene, Shape},
};

/// An obstacle in the form the spheres are tested against.
#[derive(Debug, Clone)]
enum Prim {
    /// The inverse of its pose (also as a matrix, for the lanes), and its half sides.
    Box {
        inv: Isometry3<f64>,
        m: Fixed,
        half: Vector3<f64>,
    },
    Cylinder {
        inv: Isometry3<f64>,
        m: Fixed,
        radius: f64,
        half: f64,
    },
    Sphere {
        center: Vector3<f64>,
        radius: f64,
    },
    Capsule {
        a: Vector3<f64>,
        b: Vector3<f64>,
        radius: f64,
    },
    /// Below the plane through `point` with normal `normal`.
    HalfSpace {
        point: Vector3<f64>,
        normal: Vector3<f64>,
    },
    Mesh {
        pose: parry3d_f64::math::Pose,
        mesh: Arc<parry3d_f64::shape::TriMesh>,
    },
}

#[derive(Debug, Clone)]
struct Obstacle {
    name: String,
    prim: Prim,
    /// Its exact shape in the root frame, for confirming a contact of the spheres.
    exact: (parry3d_f64::math::Pose, parry3d_f64::shape::SharedShape),
    /// A sphere around it (none: unbounded).
    bound: Option<(Vector3<f64>, f64)>,
    is_ground: bool,
}

impl Obstacle {
    fn new(o: &crate::scene::Object) -> Obstacle {
        let centre = o.pose.translation.vector;
        let (prim, reach) = match &o.shape {
            Shape::Box { size } => {
                let half = crate::scene::v3(*size) / 2.0;
                let inv = o.pose.inverse();
                (Prim::Box { inv, m: (&inv).into(), half }, Some(half.norm()))
            }
            Shape::Cylinder { radius, length } => {
                let inv = o.pose.inverse();
                (
                    Prim::Cylinder { inv, m: (&inv).into(), radius: *radius, half: length / 2.0 },
                    Some((radius * radius + length * length / 4.0).sqrt()),
                )
            }
            Shape::Sphere { radius } => (Prim::Sphere { center: centre, radius: *radius }, Some(*radius)),
            Shape::Capsule { radius, length } => {
                let axis = o.pose.rotation * Vector3::z() * (length / 2.0);
                (Prim::Capsule { a: centre - axis, b: centre + axis, radius: *radius }, Some(length / 2.0 + radius))
            }
            Shape::HalfSpace => (Prim::HalfSpace { point: centre, normal: o.pose.rotation * Vector3::z() }, None),
            Shape::Mesh { mesh, .. } => {
                let reach = mesh.vertices.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
                (Prim::Mesh { pose: exact::pose(&o.pose), mesh: Arc::new(exact::trimesh(mesh)) }, Some(reach))
            }
        };
        let (local, shape) = exact::scene_shape(&o.shape);
        let exact = (exact::pose(&(o.pose * local)), shape);
        Obstacle { name: o.name.clone(), prim, exact, bound: reach.map(|r| (centre, r)), is_ground: o.name == crate::scene::GROUND }
    }

    /// Whether a sphere at `c` of radius `r` overlaps it.
    #[inline]
    fn hits(&self, c: &Vector3<f64>, r: f64) -> bool {
        match &self.prim {
            Prim::Box { inv, half, .. } => {
                let p = inv * Point3::from(*c);
                let d = (p.coords.abs() - half).sup(&Vector3::zeros());
                d.norm_squared() < r * r
            }
            Prim::Cylinder { inv, radius, half, .. } => {
                let p = inv * Point3::from(*c);
                let dr = ((p.x * p.x + p.y * p.y).sqrt() - radius).max(0.0);
                let dz = (p.z.abs() - half).max(0.0);
                dr * dr + dz * dz < r * r
            }
            Prim::Sphere { center, radius } => (c - center).norm_squared() < (r + radius) * (r + radius),
            Prim::Capsule { a, b, radius } => {
                let ab = b - a;
                let t = if ab.norm_squared() > 0.0 { ((c - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
                (c - (a + ab * t)).norm_squared() < (r + radius) * (r + radius)
            }
            Prim::HalfSpace { point, normal } => (c - point).dot(normal) < r,
            Prim::Mesh { pose, mesh } => mesh.distance_to_point(pose, exact::vector(c), true) < r,
        }
    }

    /// In each lane of `c`, a sphere's centre against it as `(x, inflate)`: the centre's
    /// squared distance `x` to its core, m², and how far its surface stands out of that core,
    /// m (a box's and a cylinder's core is the solid itself, a sphere's its centre, a
    /// capsule's its segment): the distance is `√x − inflate` (0 or less: inside). A
    /// half-space's is not asked (its signed distance is linear); a mesh's is 0 in every lane
    /// (the one-configuration check decides).
    #[inline(always)]
    fn core_lanes(&self, c: &LaneVector) -> (L, f64) {
        let zero = L::ZERO;
        match &self.prim {
            Prim::Box { m, half, .. } => {
                let p = c.transformed(m);
                let (dx, dy, dz) = ((p.x.abs() - half.x).max(zero), (p.y.abs() - half.y).max(zero), (p.z.abs() - half.z).max(zero));
                (dx * dx + dy * dy + dz * dz, 0.0)
            }
            Prim::Cylinder { m, radius, half, .. } => {
                let p = c.transformed(m);
                let dr = ((p.x * p.x + p.y * p.y).sqrt() - *radius).max(zero);
                let dz = (p.z.abs() - *half).max(zero);
                (dr * dr + dz * dz, 0.0)
            }
            Prim::Sphere { center, radius } => (c.sub(center).norm_squared(), *radius),
            Prim::Capsule { a, b, radius } => {
                let ab = b - a;
                let ca = c.sub(a);
                let t = if ab.norm_squared() > 0.0 { (ca.dot(&ab) * (1.0 / ab.norm_squared())).max(zero).min(L::ONE) } else { zero };
                let d = LaneVector { x: ca.x - t * ab.x, y: ca.y - t * ab.y, z: ca.z - t * ab.z };
                (d.norm_squared(), *radius)
            }
            Prim::HalfSpace { .. } | Prim::Mesh { .. } => (zero, 0.0),
        }
    }
}

/// The spheres of an arm against a scene. Build one per scene; it is cheap to rebuild when
/// the scene changes (no mesh is read again).
#[derive(Debug, Clone)]
pub struct Checker {
    model: Arc<CollisionModel>,
    obstacles: Vec<Obstacle>,
    /// Per body, the obstacles it is checked against.
    against: Vec<Vec<usize>>,
    /// A contact that no planned joint can end: a link that does not move, in an obstacle.
    fixed_contact: Option<Contact>,
}

/// The lanes where a sphere touches something, and of those, the ones whose contact the
/// links' own geometry must confirm (the rest are contacts: spheres that are their links'
/// shapes, against a primitive or each other).
#[derive(Debug, Clone, Copy, Default)]
struct Touching {
    lanes: u32,
    unconfirmed: u32,
}

impl Touching {
    /// The lanes not yet touching where clearance `d` is none; `exact` when such a contact
    /// needs no confirming.
    #[inline(always)]
    fn add(&mut self, d: L, exact: bool) {
        let t = lanes::ALL & !less(L::ZERO, d) & !self.lanes;
        if !exact {
            self.unconfirmed |= t;
        }
        self.lanes |= t;
    }

    /// A contact that needs no confirming: the motion is not free, whatever the other lanes.
    #[inline(always)]
    fn is_contact(&self) -> bool {
        self.lanes & !self.unconfirmed != 0
    }

    /// Nothing more to learn from the batch: every lane touches, or one is a contact.
    #[inline(always)]
    fn is_done(&self) -> bool {
        self.lanes == lanes::ALL || self.is_contact()
    }
}

/// The pairs a motion's check still looks at: a body and an obstacle, and self pairs (by
/// index in the model's). The buffers are kept from one motion to the next.
#[derive(Debug, Clone, Default)]
pub(crate) struct NearPairs {
    obstacles: Vec<[usize; 2]>,
    selves: Vec<usize>,
    /// The pair of the last contact a motion's check found, looked at first by the next: the
    /// order of the pairs changes what a check costs, never what it answers.
    last: Option<Last>,
}

/// A pair of [`NearPairs`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Last {
    Obstacle([usize; 2]),
    Selves(usize),
}

/// What a batch's pass over the pairs has found so far ([`Checker::lanes_free_span`]).
struct Span {
    /// The longest span measured, per lane.
    enough: L,
    /// The motion's first batch.
    whole: bool,
    /// The shortest span so far, per lane.
    best: L,
    touching: Touching,
}

impl Span {
    /// The lanes, not yet touching, where a squared distance `x` is within `reach` (m): where
    /// a clearance of √x less what surrounds it could shorten the best span, or be a contact.
    /// Compared squared, so that the far pairs (most of them) take no square root and no
    /// division.
    #[inline(always)]
    fn within(&self, x: L, reach: L) -> u32 {
        let r = reach.max(L::ZERO);
        x.simd_le(r * r).to_bitmask() & !self.touching.lanes
    }

    /// On the first batch, whether a squared distance `x` is beyond `reach` plus the whole
    /// stretch's worth of motion (`lever` m per unit of t) in every lane.
    #[inline(always)]
    fn far(&self, x: L, reach: f64, lever: f64) -> bool {
        let r = self.enough * lever + reach;
        self.whole && x.simd_gt(r * r).to_bitmask() == lanes::ALL
    }
}

/// Moves `item`, where `list` has it, to the front.
fn to_front<T: PartialEq>(list: &mut [T], item: &T) {
    if let Some(i) = list.iter().position(|x| x == item) {
        list.swap(0, i);
    }
}

/// Keeps `list`'s first `kept` entries and those from `from` on: what a first batch that ended
/// before looking at entry `from` keeps (the entries it did not look at stay).
fn keep_unvisited<T: Copy>(list: &mut Vec<T>, kept: usize, from: usize) {
    list.copy_within(from.., kept);
    list.truncate(kept + list.len() - from);
}

/// The buffers of a motion's check, kept from one motion to the next.
#[derive(Debug, Clone, Default)]
pub(crate) struct MotionWork {
    /// The motion's levers.
    levers: MotionLevers,
    /// A configuration (a middle checked alone).
    q: Vec<f64>,
    /// The configurations of a batch, per joint.
    q_lanes: Vec<L>,
    /// Stretches of the motion's parameter not yet covered, coarse to fine.
    stretches: std::collections::VecDeque<(f64, f64)>,
}

impl Checker {
    /// The checker of `model` in `scene`.
    pub fn new(model: Arc<CollisionModel>, scene: &Scene) -> Checker {
        let obstacles: Vec<Obstacle> = scene.objects.iter().map(Obstacle::new).collect();
        let mut scratch = model.scratch();
        let zero: Vec<f64> = (0..model.dof()).map(|k| 0.0_f64.clamp(model.lower[k], model.upper[k])).collect();
        model.place(&zero, &mut scratch);
        let mut fixed_contact = None;
        let mut against = Vec::new();
        for (b, body) in model.bodies().iter().enumerate() {
            let mut list = Vec::new();
            for (k, o) in obstacles.iter().enumerate() {
                if o.is_ground && model.on_floor(b) {
                    continue;
                }
                if body.moves {
                    list.push(k);
                } else if fixed_contact.is_none()
                    && body.spheres.clone().any(|s| o.hits(&scratch.world[s], scratch.radius[s]))
                    && body.exact.near(&scratch.poses[body.link_id], &[(o.exact.0, &o.exact.1)], 0.0)
                {
                    fixed_contact = Some(Contact { link: body.link.clone(), other: o.name.clone(), other_is_link: false });
                }
            }
            against.push(list);
        }
        Checker { model, obstacles, against, fixed_contact }
    }

    /// The model it checks.
    pub fn model(&self) -> &Arc<CollisionModel> {
        &self.model
    }

    /// Buffers for the checks.
    pub fn scratch(&self) -> Scratch {
        self.model.scratch()
    }

    /// The first contact at `q`, naming the two bodies; none when the arm is free.
    pub fn contact(&self, q: &[f64], scratch: &mut Scratch) -> Option<Contact> {
        if let Some(c) = &self.fixed_contact {
            return Some(c.clone());
        }
        self.model.place(q, scratch);
        let bodies = self.model.bodies();
        for (b, list) in self.against.iter().enumerate() {
            for &k in list {
                if self.body_hits(b, k, 0.0, self.model.levers(), scratch) {
                    return Some(Contact { link: bodies[b].link.clone(), other: self.obstacles[k].name.clone(), other_is_link: false });
                }
            }
        }
        for &[a, b] in &self.model.self_pairs {
            if scratch.bodies_touch(&self.model, a, b) {
                return Some(Contact { link: bodies[a].link.clone(), other: bodies[b].link.clone(), other_is_link: true });
            }
        }
        None
    }

    /// Whether the arm is free at `q`.
    pub fn is_free(&self, q: &[f64], scratch: &mut Scratch) -> bool {
        self.free_within(q, 0.0, scratch)
    }

    /// Whether the arm is free at every configuration within a joint-space distance `delta`
    /// of `q`: each sphere grown by `delta` times its lever (how far its centre can move per
    /// unit of joint motion) misses everything.
    pub fn free_within(&self, q: &[f64], delta: f64, scratch: &mut Scratch) -> bool {
        self.model.place(q, scratch);
        self.placed_free_within(delta, self.model.levers(), None, scratch)
    }

    /// Whether the arm as `scratch` holds it (placed) is free within `delta` of motion, each
    /// sphere grown by `delta` times its lever in `levers`.
    /// `pairs`: the self pairs' own levers (the table of [`CollisionModel::motion_levers`]), if
    /// known, else each body's.
    fn placed_free_within(&self, delta: f64, levers: &Levers, pairs: Option<&[f64]>, scratch: &Scratch) -> bool {
        if self.fixed_contact.is_some() {
            return false;
        }
        for (b, list) in self.against.iter().enumerate() {
            for &k in list {
                if self.body_hits(b, k, delta, levers, scratch) {
                    return false;
                }
            }
        }
        !self.model.self_pairs.iter().enumerate().any(|(p, &[a, b])| match pairs {
            Some(table) => scratch.bodies_touch_within(&self.model, a, b, delta, &PairLevers::of_pair(table, &self.model, p)),
            None => scratch.bodies_touch_within(&self.model, a, b, delta, &PairLevers::of_bodies(levers, &self.model, a, b)),
        })
    }

    #[inline]
    fn body_hits(&self, b: usize, k: usize, delta: f64, levers: &Levers, scratch: &Scratch) -> bool {
        let o = &self.obstacles[k];
        let body = &self.model.bodies()[b];
        if let Some((c, r)) = o.bound {
            let reach = r + body.bound.radius + delta * levers.bound[b];
            if (scratch.centres[b] - c).norm_squared() > reach * reach {
                return false;
            }
        }
        // The spheres hold the link: when they miss, so does it; when they touch, the link's
        // own geometry says (its distance against how far it may move within `delta`).
        body.spheres.clone().any(|s| o.hits(&scratch.world[s], scratch.radius[s] + delta * levers.sphere[s]))
            && body.exact.near(&scratch.poses[body.link_id], &[(o.exact.0, &o.exact.1)], delta * levers.point[b])
    }

    /// How far along a motion the arm is sure to stay free, in each lane of `scratch.lanes`
    /// (placed by [`CollisionModel::place_lanes`]): a span of the motion's parameter t, either
    /// way, within which no sphere can reach anything (each sphere's clearance over how far it
    /// moves per unit of t, in `levers`). And, as bits, the lanes where a sphere touches
    /// something: their spans are not read (the spheres overhang the links; the links' own
    /// geometry decides, [`Checker::motion_is_free`]), and of those the ones it must decide
    /// (all but the contacts of spheres that are their links' shapes with a primitive or
    /// with each other). It stops at the first such contact that needs no deciding: the
    /// motion is not free, and no span is read.
    ///
    /// No span is measured longer than `enough` (per lane): a pair of bodies, or a body and
    /// an obstacle, whose bounds alone give that much is not looked into. `radius` holds the
    /// spheres' radii. A body's spheres are placed (in `s`) only when its bound comes near
    /// something.
    ///
    /// Only the pairs in `near` are looked at. On a motion's first batch (`whole`: its lanes'
    /// stretches make up the whole motion) a pair whose bounds alone give every lane its
    /// whole stretch is free all along the motion, and is taken out of `near` for the rest of
    /// it.
    fn lanes_free_span(
        &self,
        enough: L,
        whole: bool,
        motion: &mut MotionLevers,
        radius: &[f64],
        s: &mut LaneScratch,
        near: &mut NearPairs,
    ) -> (L, Touching) {
        if self.fixed_contact.is_some() {
            return (L::ZERO, Touching { lanes: lanes::ALL, unconfirmed: lanes::ALL });
        }
        let mut span = Span { enough, whole, best: enough, touching: Touching::default() };
        // The pair of the last contact first: the next motion's check most often ends on it.
        let selves_first = matches!(near.last, Some(Last::Selves(_)));
        for selves in [selves_first, !selves_first] {
            let done = match selves {
                true => self.selves_span(&mut span, motion, radius, s, near),
                false => self.obstacles_span(&mut span, motion, radius, s, near),
            };
            if done {
                break;
            }
        }
        (span.best, span.touching)
    }

    /// [`Checker::lanes_free_span`] over the body–obstacle pairs in `near`; true when it is
    /// done ([`Touching::is_done`]).
    fn obstacles_span(&self, span: &mut Span, motion: &MotionLevers, radius: &[f64], s: &mut LaneScratch, near: &mut NearPairs) -> bool {
        let bodies = self.model.bodies();
        let (ls, lb, inverse) = (&motion.levers.sphere, &motion.levers.bound, &motion.inverse);
        let whole = span.whole;
        let mut kept = 0;
        for n in 0..near.obstacles.len() {
            let [b, k] = near.obstacles[n];
            let (body, o) = (&bodies[b], &self.obstacles[k]);
            let mut skip = false;
            if let Some((c, r)) = o.bound {
                let x = s.centres[b].sub(&c).norm_squared();
                if span.far(x, r + body.bound.radius, lb[b]) {
                    continue;
                }
                skip = span.within(x, span.best * lb[b] + (r + body.bound.radius)) == 0;
            }
            // The body's bounding sphere against the solid itself: a board or a table top is
            // thin and wide, its own bounding sphere far larger than it.
            if !skip && matches!(o.prim, Prim::Box { .. } | Prim::Cylinder { .. } | Prim::Capsule { .. }) {
                let (x, inflate) = o.core_lanes(&s.centres[b]);
                if span.far(x, inflate + body.bound.radius, lb[b]) {
                    continue;
                }
                skip = span.within(x, span.best * lb[b] + (inflate + body.bound.radius)) == 0;
            }
            if let (false, Prim::HalfSpace { point, normal }) = (skip, &o.prim) {
                // Every sphere is at least as far above the plane as the body's bound's
                // lowest point, and moves no faster than the body's fastest.
                let d = s.centres[b].sub(point).dot(normal) - body.bound.radius;
                if whole && less(span.enough * lb[b], d) == lanes::ALL {
                    continue;
                }
                let lanes = lanes::ALL & !span.touching.lanes;
                skip = less(span.best * lb[b], d) & lanes == lanes;
            }
            if whole {
                near.obstacles[kept] = [b, k];
                kept += 1;
            }
            if skip {
                continue;
            }
            self.model.place_spheres_lanes(b, s);
            // The body's spheres' slices, walked together (no index checked per sphere).
            let at = body.spheres.clone();
            let (world, radius, ls, inverse) = (&s.world[at.clone()], &radius[at.clone()], &ls[at.clone()], &inverse[at]);
            if let Prim::HalfSpace { point, normal } = &o.prim {
                for ((w, &r), &inverse) in world.iter().zip(radius).zip(inverse) {
                    let d = w.sub(point).dot(normal) - r;
                    span.touching.add(d, body.spheres_are_its_shapes);
                    span.best = span.best.min(d * inverse);
                }
            } else {
                // A mesh's spheres always touch it (the one-configuration check decides).
                let exact = body.spheres_are_its_shapes && !matches!(o.prim, Prim::Mesh { .. });
                for (((w, &r), &l), &inverse) in world.iter().zip(radius).zip(ls).zip(inverse) {
                    let (x, inflate) = o.core_lanes(w);
                    let r = inflate + r;
                    if span.within(x, span.best * l + r) == 0 {
                        continue;
                    }
                    let d = x.sqrt() - r;
                    span.touching.add(d, exact);
                    span.best = span.best.min(d * inverse);
                }
            }
            if span.touching.is_done() {
                if span.touching.is_contact() {
                    near.last = Some(Last::Obstacle([b, k]));
                }
                if whole {
                    keep_unvisited(&mut near.obstacles, kept, n + 1);
                }
                return true;
            }
        }
        if whole {
            near.obstacles.truncate(kept);
        }
        false
    }

    /// [`Checker::lanes_free_span`] over the self pairs in `near`; true when it is done.
    fn selves_span(&self, span: &mut Span, motion: &mut MotionLevers, radius: &[f64], s: &mut LaneScratch, near: &mut NearPairs) -> bool {
        let bodies = self.model.bodies();
        let table = motion.pairs(&self.model);
        let whole = span.whole;
        let mut kept = 0;
        for n in 0..near.selves.len() {
            let p = near.selves[n];
            let [a, b] = self.model.self_pairs[p];
            let (ba, bb) = (&bodies[a], &bodies[b]);
            let PairLevers { a: la, b: lk, bound: [lba, lbb], .. } = PairLevers::of_pair(table, &self.model, p);
            let exact = ba.spheres_are_its_shapes && bb.spheres_are_its_shapes;
            let x = s.centres[a].minus(&s.centres[b]).norm_squared();
            if span.far(x, ba.bound.radius + bb.bound.radius, lba + lbb) {
                continue;
            }
            if whole {
                near.selves[kept] = p;
                kept += 1;
            }
            if span.within(x, span.best * (lba + lbb) + (ba.bound.radius + bb.bound.radius)) == 0 {
                continue;
            }
            self.model.place_spheres_lanes(a, s);
            let (centre, rb) = (s.centres[b], bb.bound.radius);
            for (i, &li) in ba.spheres.clone().zip(la) {
                let (wi, ri) = (s.world[i], radius[i]);
                if span.within(wi.minus(&centre).norm_squared(), span.best * (li + lbb) + (ri + rb)) == 0 {
                    continue;
                }
                self.model.place_spheres_lanes(b, s);
                let at = bb.spheres.clone();
                for ((wk, &rk), &lk) in s.world[at.clone()].iter().zip(&radius[at]).zip(lk) {
                    let (r, lever) = (ri + rk, li + lk);
                    let x = wi.minus(wk).norm_squared();
                    if span.within(x, span.best * lever + r) == 0 {
                        continue;
                    }
                    let d = x.sqrt() - r;
                    span.touching.add(d, exact);
                    span.best = span.best.min(d / lever);
                }
            }
            if span.touching.is_done() {
                if span.touching.is_contact() {
                    near.last = Some(Last::Selves(p));
                }
                if whole {
                    keep_unvisited(&mut near.selves, kept, n + 1);
                }
                return true;
            }
        }
        if whole {
            near.selves.truncate(kept);
        }
        false
    }

    /// Whether the straight motion from `a` to `b` (joint space) is free, everywhere along it
    /// and not only at samples. A check at the middle of a stretch of the motion gives how far
    /// along it the arm's spheres are sure to stay clear (`lanes_free_span`: each
    /// sphere's clearance over how far it moves per unit of the motion, Σ_k |b_k − a_k| ρ_k,
    /// its own lever per joint), which covers a stretch around it; what is left uncovered is
    /// checked at its middle in turn, coarse to fine. Where the spheres touch something (they
    /// overhang their links), the middle is checked on the links' convex hulls with every
    /// point grown by how far it can move over half the stretch: free so, the whole stretch
    /// is; not, and the middle itself in contact, the motion is not free; else the stretch is
    /// halved; spheres that are the links' own shapes (a spherized description's) touching a
    /// primitive or each other are a contact as they are. It ends when a check finds a
    /// contact (not free) or what is left is so short
    /// that no point of the arm moves `tolerance` (m) along it from a checked, free middle
    /// (free, to within that tolerance).
    ///
    /// The middles of eight stretches are checked at once, in SIMD lanes (the crate's `lanes`):
    /// FK, every sphere placed, and their clearances.
    ///
    /// `checks` counts the configurations checked (a middle once; once more when its hull
    /// check is grown and fails).
    pub fn motion_is_free(&self, a: &[f64], b: &[f64], tolerance: f64, scratch: &mut Scratch, checks: &mut u64) -> bool {
        // The scratch's buffers for a motion, lent out for this one.
        let mut work = std::mem::take(&mut scratch.work);
        // m per unit of t: how far each point of the arm moves along the whole motion.
        self.model.motion_levers(a, b, &mut work.levers);
        // Every pair, until the first batch says which are far all along.
        let near = &mut scratch.near;
        near.obstacles.clear();
        near.obstacles.extend(self.against.iter().enumerate().flat_map(|(b, list)| list.iter().map(move |&k| [b, k])));
        near.selves.clear();
        near.selves.extend(0..self.model.self_pairs.len());
        match near.last {
            Some(Last::Obstacle(pair)) => to_front(&mut near.obstacles, &pair),
            Some(Last::Selves(p)) => to_front(&mut near.selves, &p),
            None => {}
        }
        let free = self.motion_is_free_with(a, b, tolerance, &mut work, scratch, checks);
        scratch.work = work;
        free
    }

    fn motion_is_free_with(
        &self,
        a: &[f64],
        b: &[f64],
        tolerance: f64,
        work: &mut MotionWork,
        scratch: &mut Scratch,
        checks: &mut u64,
    ) -> bool {
        let MotionWork { levers: motion, q, q_lanes, stretches } = work;
        let lever = motion.levers.max();
        q.clear();
        q.resize(a.len(), 0.0);
        q_lanes.clear();
        q_lanes.resize(a.len(), L::ZERO);
        stretches.clear();
        stretches.push_back((0.0, 1.0));
        let mut batch = [(0.0, 0.0); LANES];
        let mut whole = true;
        while !stretches.is_empty() {
            // Lanes left empty take halves of the longest stretches: checked at no cost.
            while stretches.len() < LANES {
                let (k, &(t0, t1)) =
                    stretches.iter().enumerate().max_by(|x, y| (x.1 .1 - x.1 .0).total_cmp(&(y.1 .1 - y.1 .0))).expect("not empty");
                let m = (t0 + t1) / 2.0;
                stretches[k] = (t0, m);
                stretches.push_back((m, t1));
            }
            let n = stretches.len().min(LANES);
            for (slot, stretch) in batch.iter_mut().zip(stretches.drain(..n)) {
                *slot = stretch;
            }
            // Lanes past the n-th repeat the last stretch (their answers are not read).
            let padded: [(f64, f64); LANES] = std::array::from_fn(|k| batch[k.min(n - 1)]);
            let middle = padded.map(|(t0, t1)| (t0 + t1) / 2.0);
            // A span as long as half the stretch covers it.
            let half = padded.map(|(t0, t1)| (t1 - t0) / 2.0);
            let t = L::from(middle);
            for (q, (a, b)) in q_lanes.iter_mut().zip(a.iter().zip(b)) {
                *q = L::splat(*a) + L::splat(b - a) * t;
            }
            *checks += n as u64;
            self.model.place_lanes(q_lanes, &mut scratch.lanes);
            let (spans, touching) =
                self.lanes_free_span(L::from(half), whole, motion, &scratch.radius, &mut scratch.lanes, &mut scratch.near);
            whole = false;
            if touching.is_contact() {
                // Spheres that are the links' shapes touch at a middle: a contact (the spans
                // were left unfinished).
                return false;
            }
            let spans = spans.to_array();
            for (k, &(t0, t1)) in batch.iter().enumerate().take(n) {
                let (m, half) = (middle[k], half[k]);
                if touching.lanes & (1 << k) == 0 {
                    let span = spans[k];
                    if half * lever < tolerance {
                        continue;
                    }
                    if m - span > t0 {
                        stretches.push_back((t0, m - span));
                    }
                    if m + span < t1 {
                        stretches.push_back((m + span, t1));
                    }
                    continue;
                }
                for (x, (a, b)) in q.iter_mut().zip(a.iter().zip(b)) {
                    *x = a + (b - a) * m;
                }
                self.model.place(q, scratch);
                let (levers, pairs) = motion.with_pairs(&self.model);
                if self.placed_free_within(half, levers, Some(pairs), scratch) {
                    continue;
                }
                *checks += 1;
                // The arm is placed at the middle already: the same configuration, ungrown.
                if !self.placed_free_within(0.0, levers, Some(pairs), scratch) {
                    return false;
                }
                if half * lever < tolerance {
                    continue;
                }
                stretches.push_back((t0, m));
                stretches.push_back((m, t1));
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelOptions;
    use braco_robot::Robot;
    use rand::{Rng, SeedableRng};

    /// A motion's check sets aside, after its first batch, the pairs whose bounds alone keep
    /// them apart all along it: along random motions of the UR5 among a board, a block, a
    /// post, a bar and a ball (and the floor), no sphere of a set-aside pair touches the other
    /// side anywhere, at 200 points, and some pairs are set aside and some kept.
    #[test]
    fn a_pair_set_aside_after_the_first_batch_stays_apart_all_along_the_motion() {
        let robot = Robot::builtin("ur5").unwrap();
        let model = Arc::new(CollisionModel::new(&robot, &ModelOptions { samples: 0, cache_dir: None, ..Default::default() }).unwrap());
        let scene = Scene::from_yaml(include_str!("../tests/fixtures/ur5_clutter.yaml"), "ur5_clutter.yaml".as_ref()).unwrap();
        let checker = Checker::new(model.clone(), &scene);
        let (mut scratch, mut at) = (checker.scratch(), checker.scratch());
        let every: usize = checker.against.iter().map(Vec::len).sum();
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        let (mut set_aside, mut kept) = (0, 0);
        for _ in 0..300 {
            let a: Vec<f64> = (0..model.dof()).map(|k| rng.random_range(model.lower[k].max(-3.0)..=model.upper[k].min(3.0))).collect();
            let b: Vec<f64> = a.iter().map(|x| x + rng.random_range(-1.5..1.5)).collect();
            checker.motion_is_free(&a, &b, 1e-4, &mut scratch, &mut 0);
            let near = scratch.near.clone();
            set_aside += every - near.obstacles.len() + model.self_pairs.len() - near.selves.len();
            kept += near.obstacles.len() + near.selves.len();
            for step in 0..=200 {
                let t = step as f64 / 200.0;
                let q: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + (y - x) * t).collect();
                model.place(&q, &mut at);
                for (body, list) in checker.against.iter().enumerate() {
                    for &k in list.iter().filter(|&&k| !near.obstacles.contains(&[body, k])) {
                        let o = &checker.obstacles[k];
                        for i in model.bodies()[body].spheres.clone() {
                            assert!(!o.hits(&at.world[i], at.radius[i]), "{a:?} → {b:?} at t = {t}: sphere {i} touches `{}`", o.name);
                        }
                    }
                }
                for (p, &[x, y]) in model.self_pairs.iter().enumerate().filter(|(p, _)| !near.selves.contains(p)) {
                    for i in model.bodies()[x].spheres.clone() {
                        for k in model.bodies()[y].spheres.clone() {
                            let r = at.radius[i] + at.radius[k];
                            assert!(
                                (at.world[i] - at.world[k]).norm() > r,
                                "{a:?} → {b:?} at t = {t}: pair {p}'s spheres {i} and {k} touch"
                            );
                        }
                    }
                }
            }
        }
        assert!(set_aside > 0 && kept > 0, "{set_aside} pairs set aside, {kept} kept");
    }
}
