//! The arm as the planner sees it: its links' spheres, moved by the planned joints, and the
//! pairs of links that may touch each other.

use std::{collections::HashMap, ops::Range, path::Path};

use nalgebra::{Isometry3, Point3};
use rand::{Rng, SeedableRng};

use braco_kinematics::Chain;
use braco_robot::{LinkId, Robot, Shape as LinkShape};

use crate::{
    lanes::{self, LanePose, LaneVector, L, LANES},
    spheres::{self, Sphere},
};

/// How a [`CollisionModel`] is built.
#[derive(Debug, Clone)]
pub struct ModelOptions {
    /// The chain's tip link (none: the robot's end effector, as the kinematics takes it).
    pub tip: Option<String>,
    /// Values of the movable joints that are not planned (a gripper's fingers), rad or m, by
    /// joint name; a joint not named stays at 0 (or the limit nearest 0).
    pub fixed: HashMap<String, f64>,
    /// An SRDF's `disable_collisions`, used as they are instead of sampling.
    pub srdf: Option<Srdf>,
    /// Random configurations sampled to find the pairs of links that never touch (MoveIt's
    /// Setup Assistant samples 10 000 by default).
    pub samples: usize,
    /// The sampling's seed.
    pub seed: u64,
    /// Where the spheres and the chosen pairs are kept between runs ([`crate::cache`]; none:
    /// made again every time). Default: [`crate::cache::default_dir`].
    pub cache_dir: Option<std::path::PathBuf>,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions { tip: None, fixed: HashMap::new(), srdf: None, samples: 10_000, seed: 0, cache_dir: crate::cache::default_dir() }
    }
}

impl ModelOptions {
    /// The options that change what is made (not where it is kept), in words: the cache's key.
    fn cache_key(&self) -> String {
        let mut fixed: Vec<_> = self.fixed.iter().collect();
        fixed.sort_by(|a, b| a.0.cmp(b.0));
        format!("{:?} {:?} {} {} {fixed:?}", self.tip, self.srdf, self.samples, self.seed)
    }
}

/// What a model keeps on disk ([`crate::cache`]), by link name.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Derived {
    /// Per body (link name): its spheres as `[x, y, z, radius]`, m, in the link frame, each
    /// number as its f64 bits (a decimal text may not read back to the same bits).
    bodies: Vec<(String, Vec<[u64; 4]>)>,
    /// Pairs of bodies (indices into `bodies`) checked against each other.
    self_pairs: Vec<[usize; 2]>,
    /// Pairs not checked, and why.
    skipped_pairs: Vec<([usize; 2], PairReason)>,
    /// Per body: stands on the floor.
    on_floor: Vec<bool>,
}

/// The pairs of links an SRDF says are never checked against each other.
#[derive(Debug, Clone, Default)]
pub struct Srdf {
    /// `(link1, link2, reason)`, in file order.
    pub disabled: Vec<(String, String, String)>,
}

/// What is wrong with an SRDF or a model's options.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file cannot be read.
    #[error("cannot read the SRDF {}: {source}", file.display())]
    Read {
        /// The file.
        file: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not XML.
    #[error("{}: not XML: {source}", file.display())]
    Xml {
        /// The file.
        file: std::path::PathBuf,
        /// Why, with its position.
        #[source]
        source: roxmltree::Error,
    },
    /// A link the robot does not have.
    #[error("{file}:{line}: <disable_collisions> names link `{link}`, which robot `{robot}` does not have")]
    UnknownLink {
        /// Where.
        file: String,
        /// 1-based.
        line: u32,
        /// The name.
        link: String,
        /// The robot.
        robot: String,
    },
    /// A fixed joint value for a joint the robot does not have, or one that is planned.
    #[error("cannot hold joint `{joint}` at a value: {why}")]
    Fixed {
        /// The name.
        joint: String,
        /// Why.
        why: String,
    },
    /// The chain cannot be built.
    #[error(transparent)]
    Kinematics(#[from] braco_kinematics::KinematicsError),
}

impl Srdf {
    /// Reads an SRDF's `<disable_collisions>`; link names are checked against `robot`.
    pub fn from_file(path: &Path, robot: &Robot) -> Result<Srdf, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read { file: path.into(), source })?;
        Srdf::parse(&text, &path.display().to_string(), robot)
    }

    /// Reads SRDF text; `file` names it in errors.
    pub fn parse(text: &str, file: &str, robot: &Robot) -> Result<Srdf, ModelError> {
        let doc = roxmltree::Document::parse(text).map_err(|source| ModelError::Xml { file: file.into(), source })?;
        let mut disabled = Vec::new();
        for node in doc.descendants().filter(|n| n.has_tag_name("disable_collisions")) {
            let line = doc.text_pos_at(node.range().start).row;
            let link = |attr: &str| -> Result<String, ModelError> {
                let name = node.attribute(attr).unwrap_or("").to_string();
                if robot.link_id(&name).is_none() {
                    return Err(ModelError::UnknownLink { file: file.into(), line, link: name, robot: robot.name.clone() });
                }
                Ok(name)
            };
            let (a, b) = (link("link1")?, link("link2")?);
            disabled.push((a, b, node.attribute("reason").unwrap_or("").to_string()));
        }
        Ok(Srdf { disabled })
    }
}

/// Why a pair of links is not checked against each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PairReason {
    /// Parent and child of one joint (they touch at the joint).
    Adjacent,
    /// No joint moves one against the other.
    Rigid,
    /// They touched in none of the sampled configurations.
    Never,
    /// They touched in all of them.
    Always,
    /// The SRDF says so.
    Srdf,
}

/// The value of one tree joint: a planned joint (`q[index] · multiplier + offset`, a mimic
/// joint of a planned one too) or a constant.
#[derive(Debug, Clone, Copy)]
enum Value {
    Planned { index: usize, multiplier: f64, offset: f64 },
    Constant(f64),
}

/// One tree joint as the lanes place it ([`CollisionModel::place_lanes`]): its constant part
/// (the origin, and a joint not planned at its value) and how a planned value moves it.
#[derive(Debug, Clone)]
struct LaneJoint {
    parent: LinkId,
    child: LinkId,
    origin: lanes::Fixed,
    motion: LaneMotion,
}

#[derive(Debug, Clone)]
enum LaneMotion {
    Still,
    Turn { index: usize, multiplier: f64, offset: f64, axis: lanes::Axis },
    Slide { index: usize, multiplier: f64, offset: f64, axis: nalgebra::Vector3<f64> },
}

/// The joints the lanes place, from the tree's (parent first): a joint whose subtree holds no
/// body is left out, and one that does not move into a link with no body of its own is folded
/// into the joints below it (their origins composed with its), so that the lanes place only
/// the links that carry a body or move one.
fn lane_joints(robot: &Robot, tree: impl Iterator<Item = (LinkId, LinkId, Isometry3<f64>, LaneMotion)>, bodies: &[Body]) -> Vec<LaneJoint> {
    let mut carries = vec![false; robot.links.len()];
    for body in bodies {
        for &j in &robot.path_to(body.link_id) {
            carries[robot.joints[j].parent] = true;
        }
        carries[body.link_id] = true;
    }
    let has_body: Vec<bool> = (0..robot.links.len()).map(|l| bodies.iter().any(|b| b.link_id == l)).collect();
    // Per link folded away, the link it hangs from and how.
    let mut folded: Vec<Option<(LinkId, Isometry3<f64>)>> = vec![None; robot.links.len()];
    let mut out = Vec::new();
    for (mut parent, child, mut origin, motion) in tree {
        if !carries[child] {
            continue;
        }
        if let Some((above, before)) = folded[parent] {
            (parent, origin) = (above, before * origin);
        }
        if matches!(motion, LaneMotion::Still) && !has_body[child] {
            folded[child] = Some((parent, origin));
            continue;
        }
        out.push(LaneJoint { parent, child, origin: (&origin).into(), motion });
    }
    out
}

/// A link with collision geometry.
#[derive(Debug, Clone)]
pub struct Body {
    /// The link's name.
    pub link: String,
    /// The link.
    pub link_id: LinkId,
    /// Its spheres in [`CollisionModel::spheres`].
    pub spheres: Range<usize>,
    /// A sphere around all of its spheres, in the link frame.
    pub bound: Sphere,
    /// Whether a planned joint moves it.
    pub moves: bool,
    /// Its collision shapes, as the description gives them (for the exact check).
    pub shapes: Vec<LinkShape>,
    /// The same as parry shapes, each mesh as its convex hull: what a contact of the spheres
    /// is confirmed on.
    pub(crate) exact: crate::geometry::LinkGeometry,
    /// Whether its shapes are all spheres (a spherized description's, as VAMP's Panda): its
    /// spheres are then its shapes, to within [`spheres::SLACK`], and a contact of theirs with
    /// a primitive or another such link needs no confirming.
    pub(crate) spheres_are_its_shapes: bool,
}

/// The arm as the planner sees it. Build it once per robot, tip and finger values.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    robot: String,
    /// The planned joints' names, lower and upper limits (a continuous joint: −π, π).
    pub(crate) names: Vec<String>,
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    continuous: Vec<bool>,
    chain: Chain,
    /// Per tree joint, in an order where a parent link comes before its children.
    order: Vec<usize>,
    values: Vec<Value>,
    /// The joints of `order`, as the lanes place them.
    lane_joints: Vec<LaneJoint>,
    bodies: Vec<Body>,
    /// The spheres of every body, each in its link's frame, grouped by body.
    spheres: Vec<Sphere>,
    /// How far the arm's points can move at most, m, when the planned joints move by a
    /// joint-space (Euclidean) distance of 1: the norms of [`CollisionModel::rho`]'s rows.
    levers: Levers,
    /// Per sphere, then per planned joint (`dof` a sphere), m per rad (or per m): a bound on
    /// how far its centre moves when that joint alone moves by 1. A motion Δq moves it at most
    /// Σ_k |Δq_k| ρ_k ([`CollisionModel::motion_levers`]).
    rho: Vec<f64>,
    /// Per body, then per planned joint (`dof` a body): the sum of |multiplier| over the tree
    /// joints on its way from the root that that planned joint moves (1 for a joint, more
    /// with its mimics). A point at distance r from a sphere's centre moves at most
    /// r Σ_k w_k |Δq_k| farther than the centre.
    moved_by: Vec<f64>,
    /// `rho` and `moved_by` per planned joint, then per sphere (or body): what a motion's
    /// levers sum, a joint at a time over every sphere ([`CollisionModel::motion_levers`]).
    rho_by_joint: Vec<f64>,
    moved_by_joint: Vec<f64>,
    /// Pairs of bodies checked against each other.
    pub(crate) self_pairs: Vec<[usize; 2]>,
    /// The sides of the self pairs, each once: a body and the planned joints that move it
    /// relative to the other body of a pair (those that drive a tree joint below the two
    /// links' common ancestor; the joints above it carry both bodies together and change no
    /// distance between them), with where its levers start in
    /// the pair table of [`CollisionModel::motion_levers`].
    sides: Vec<Side>,
    /// Per self pair, where its two sides' sphere levers lie in the pair table of
    /// [`CollisionModel::motion_levers`] (each side's bound's lever just after them, then its
    /// points').
    pair_sides: Vec<[Range<usize>; 2]>,
    /// Pairs of bodies not checked, with why.
    pub(crate) skipped_pairs: Vec<([usize; 2], PairReason)>,
    /// Bodies that touch the floor in every sampled configuration (a base standing on it):
    /// they are not checked against the floor.
    pub(crate) on_floor: Vec<bool>,
    /// Whether the spheres and pairs were read from the cache.
    from_cache: bool,
    robot_model: Robot,
}

impl CollisionModel {
    /// The model of `robot`'s chain to its tip.
    pub fn new(robot: &Robot, options: &ModelOptions) -> Result<CollisionModel, ModelError> {
        let chain = Chain::new(robot, options.tip.as_deref())?;
        let planned: Vec<&str> = chain.joints().iter().map(|j| j.name.as_str()).collect();
        for name in options.fixed.keys() {
            let Some(j) = robot.joint_id(name) else {
                return Err(ModelError::Fixed { joint: name.clone(), why: format!("robot `{}` has no such joint", robot.name) });
            };
            if planned.contains(&name.as_str()) {
                return Err(ModelError::Fixed { joint: name.clone(), why: "it is one of the planned joints".into() });
            }
            if !robot.joints[j].kind.is_movable() {
                return Err(ModelError::Fixed { joint: name.clone(), why: "it is not a movable joint".into() });
            }
        }
        let mut values = Vec::with_capacity(robot.joints.len());
        for (j, joint) in robot.joints.iter().enumerate() {
            let (leader, multiplier, offset) = robot.mimic_leader(j);
            let leader_name = &robot.joints[leader].name;
            let value = match planned.iter().position(|n| n == leader_name) {
                Some(index) if joint.kind.is_movable() => Value::Planned { index, multiplier, offset },
                _ if !joint.kind.is_movable() => Value::Constant(0.0),
                _ => {
                    let l = &robot.joints[leader].limits;
                    let v = options.fixed.get(leader_name).copied().unwrap_or(0.0_f64.clamp(l.lower, l.upper));
                    Value::Constant(multiplier * v + offset)
                }
            };
            values.push(value);
        }
        // Joints parent-first.
        let mut order = Vec::new();
        let mut stack = vec![robot.root];
        while let Some(link) = stack.pop() {
            for &j in &robot.links[link].child_joints {
                order.push(j);
                stack.push(robot.joints[j].child);
            }
        }
        // The spheres and pairs kept from an earlier build, if they fit this robot's links.
        let cache_file = options.cache_dir.as_deref().map(|d| crate::cache::file(d, robot, &options.cache_key()));
        let with_geometry: Vec<&str> = robot.links.iter().filter(|l| !l.collisions.is_empty()).map(|l| l.name.as_str()).collect();
        let cached = cache_file.as_deref().and_then(crate::cache::read::<Derived>).filter(|c| {
            let n = c.bodies.len();
            c.bodies.iter().map(|(name, _)| name.as_str()).eq(with_geometry.iter().copied())
                && c.on_floor.len() == n
                && c.self_pairs.iter().chain(c.skipped_pairs.iter().map(|(p, _)| p)).all(|p| p[0] < n && p[1] < n)
        });
        let mut bodies = Vec::new();
        let mut all = Vec::new();
        for (id, link) in robot.links.iter().enumerate() {
            if link.collisions.is_empty() {
                continue;
            }
            let cover = match &cached {
                Some(c) => c.bodies[bodies.len()]
                    .1
                    .iter()
                    .map(|s| s.map(f64::from_bits))
                    .map(|s| Sphere { center: nalgebra::Vector3::new(s[0], s[1], s[2]), radius: s[3] })
                    .collect(),
                None => spheres::cover_link(&link.collisions),
            };
            let start = all.len();
            all.extend(cover.iter().copied());
            let moves = robot.path_to(id).iter().any(|&j| matches!(values[j], Value::Planned { .. }));
            bodies.push(Body {
                link: link.name.clone(),
                link_id: id,
                spheres: start..all.len(),
                bound: bound(&cover),
                moves,
                shapes: link.collisions.clone(),
                exact: crate::geometry::LinkGeometry::hulls(&link.collisions),
                spheres_are_its_shapes: link.collisions.iter().all(|c| matches!(c.geometry, braco_robot::Geometry::Sphere { .. })),
            });
        }
        let (lower, upper) = chain
            .joints()
            .iter()
            .map(|j| if j.continuous || !j.lower.is_finite() { (-std::f64::consts::PI, std::f64::consts::PI) } else { (j.lower, j.upper) })
            .unzip();
        let continuous = chain.joints().iter().map(|j| j.continuous || !j.lower.is_finite()).collect();
        let tree_joints = order.iter().map(|&j| {
            let joint = &robot.joints[j];
            let (index, multiplier, offset) = match values[j] {
                Value::Planned { index, multiplier, offset } => (index, multiplier, offset),
                // Not planned: the joint at its value, folded into its origin.
                Value::Constant(v) => return (joint.parent, joint.child, joint.transform(v), LaneMotion::Still),
            };
            let motion = match joint.kind {
                braco_robot::JointKind::Prismatic => LaneMotion::Slide { index, multiplier, offset, axis: joint.axis.into_inner() },
                braco_robot::JointKind::Revolute | braco_robot::JointKind::Continuous => {
                    LaneMotion::Turn { index, multiplier, offset, axis: lanes::Axis::new(&joint.axis) }
                }
                _ => LaneMotion::Still,
            };
            (joint.parent, joint.child, joint.origin, motion)
        });
        let lane_joints = lane_joints(robot, tree_joints, &bodies);
        let mut model = CollisionModel {
            lane_joints,
            continuous,
            robot: robot.name.clone(),
            names: planned.iter().map(|s| s.to_string()).collect(),
            lower,
            upper,
            order,
            values,
            on_floor: vec![false; bodies.len()],
            from_cache: cached.is_some(),
            levers: Levers::default(),
            rho: Vec::new(),
            moved_by: Vec::new(),
            rho_by_joint: Vec::new(),
            moved_by_joint: Vec::new(),
            bodies,
            spheres: all,
            self_pairs: Vec::new(),
            sides: Vec::new(),
            pair_sides: Vec::new(),
            skipped_pairs: Vec::new(),
            robot_model: robot.clone(),
            chain,
        };
        model.rho = (0..model.bodies.len())
            .flat_map(|b| model.bodies[b].spheres.clone().map(move |s| (b, s)))
            .flat_map(|(b, s)| model.rho(robot, model.bodies[b].link_id, &model.spheres[s].center))
            .collect();
        model.moved_by = model
            .bodies
            .iter()
            .flat_map(|b| {
                let mut w = vec![0.0; model.dof()];
                for j in robot.path_to(b.link_id) {
                    if let Value::Planned { index, multiplier, .. } = model.values[j] {
                        w[index] += multiplier.abs();
                    }
                }
                w
            })
            .collect();
        // The Euclidean levers: ‖ρ‖ per sphere (Cauchy–Schwarz: Σ_k |Δq_k| ρ_k ≤ |Δq| ‖ρ‖).
        let dof = model.dof();
        let by_joint =
            |table: &[f64], rows: usize| -> Vec<f64> { (0..dof).flat_map(|k| (0..rows).map(move |i| table[i * dof + k])).collect() };
        model.rho_by_joint = by_joint(&model.rho, model.spheres.len());
        model.moved_by_joint = by_joint(&model.moved_by, model.bodies.len());
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let sphere: Vec<f64> = rows(&model.rho, dof, model.spheres.len()).map(norm).collect();
        // A point of the geometry lies within a sphere's radius r of its centre, so its
        // distance from each joint's origin is at most r more, and its lever at most r·‖w‖ more
        // (w: the weights of the planned joints that move it; √n for n joints, no mimics).
        let reach: Vec<f64> = rows(&model.moved_by, dof, model.bodies.len()).map(norm).collect();
        let mut levers = Levers { sphere, ..Default::default() };
        model.bodies_levers(&mut levers, |b| reach[b]);
        model.levers = levers;
        match cached {
            Some(c) => {
                model.self_pairs = c.self_pairs;
                model.skipped_pairs = c.skipped_pairs;
                model.on_floor = c.on_floor;
            }
            None => {
                model.choose_pairs(robot, options);
                if let Some(file) = &cache_file {
                    crate::cache::write(file, &model.derived());
                }
            }
        }
        model.relate_pairs(robot);
        Ok(model)
    }

    /// m per rad, per planned joint: a bound on how far a point of `link` (at `local` in its
    /// frame) moves when that joint alone moves by 1. A revolute joint moves it by its angle
    /// times the point's distance from the axis, at most the distance from the joint's origin:
    /// the sum of the joint origins after it on the way to the link, and the point's distance
    /// from the link's origin; a prismatic joint by its travel. A motion Δq moves the point at
    /// most Σ_k |Δq_k| ρ_k.
    fn rho(&self, robot: &Robot, link: LinkId, local: &nalgebra::Vector3<f64>) -> Vec<f64> {
        let path = robot.path_to(link);
        let mut rho = vec![0.0; self.dof()];
        for (i, &j) in path.iter().enumerate() {
            if let Value::Planned { index, multiplier, .. } = self.values[j] {
                let arm = if robot.joints[j].kind == braco_robot::JointKind::Prismatic {
                    1.0
                } else {
                    path[i + 1..].iter().map(|&k| robot.joints[k].origin.translation.vector.norm()).sum::<f64>() + local.norm()
                };
                rho[index] += multiplier.abs() * arm;
            }
        }
        rho
    }

    /// The bodies' levers from their spheres' (`levers.sphere`): each body's bound grows by its
    /// spheres' largest, and a point of its geometry by its sphere's lever plus the sphere's
    /// radius times `reach(body)` (how far a point at 1 m from a joint's origin moves, at most).
    fn bodies_levers(&self, levers: &mut Levers, reach: impl Fn(usize) -> f64) {
        levers.bound.clear();
        levers.point.clear();
        for (b, body) in self.bodies.iter().enumerate() {
            let (r, mut bound, mut point) = (reach(b), 0.0_f64, 0.0_f64);
            for s in body.spheres.clone() {
                bound = larger(bound, levers.sphere[s]);
                point = larger(point, levers.sphere[s] + self.spheres[s].radius * r);
            }
            levers.bound.push(bound);
            levers.point.push(point);
        }
    }

    /// The levers of the straight motion from `a` to `b`, into `out` (its buffers kept from
    /// one motion to the next: no allocation once they have grown).
    ///
    /// In the root frame, m per unit of the motion's parameter t ∈ [0, 1]: a sphere's centre
    /// moves at most Σ_k |b_k − a_k| ρ_k along it, and a point of a body's geometry at most
    /// its sphere's radius times Σ_k w_k |b_k − a_k| (the weights of the joints that move the
    /// body) more. Never more than the Euclidean levers times |b − a|, and less when the
    /// motion is not along the joints that move a sphere the most.
    ///
    /// For the self pairs: how fast the distance between a sphere of one body of a pair and
    /// the other body can change. Only the joints that move one body relative to the other
    /// count (Σ_k |b_k − a_k| ρ_k over them): the distance between two points is the same in
    /// any frame, and in the frame of the two links' common ancestor the joints above it do
    /// not move them. A table of each side's (a body against the pairs it shares a common
    /// ancestor with): its spheres', then the largest of them (its bound's), then its lever
    /// for any point of its geometry; [`PairLevers::of_pair`] reads a pair's. The table is
    /// built when first asked for ([`MotionLevers::pairs`]): a motion whose check ends on its
    /// first contact with an obstacle never needs it.
    pub(crate) fn motion_levers(&self, a: &[f64], b: &[f64], out: &mut MotionLevers) {
        let dof = self.dof();
        out.dq.clear();
        out.dq.extend(a.iter().zip(b).map(|(x, y)| (y - x).abs()));
        let dq = &out.dq;
        // Per sphere (then per body), Σ_{k ≥ c} ρ_k |Δq_k| for every c, column c after column
        // c + 1 over every sphere: the root frame's levers are column 0; a side whose joints
        // are all those from c on that move its body (a serial chain's, below a common
        // ancestor) reads its levers in column c.
        let suffix = |by_joint: &[f64], rows: usize, out: &mut Vec<f64>| {
            // The last column (the sums from past the last joint) stays 0.
            if out.len() != rows * (dof + 1) {
                out.clear();
                out.resize(rows * (dof + 1), 0.0);
            }
            for (k, d) in dq.iter().enumerate().rev() {
                let (column, next) = out[k * rows..(k + 2) * rows].split_at_mut(rows);
                // In lanes, then the rows left over.
                let (column, next, by) = (&mut column[..rows], &next[..rows], &by_joint[k * rows..][..rows]);
                let whole = rows - rows % LANES;
                let d_lanes = L::splat(*d);
                for i in (0..whole).step_by(LANES) {
                    let lane = |x: &[f64]| L::from(<[f64; LANES]>::try_from(&x[i..i + LANES]).expect("LANES values"));
                    column[i..i + LANES].copy_from_slice(&(lane(next) + lane(by) * d_lanes).to_array());
                }
                for i in whole..rows {
                    column[i] = next[i] + by[i] * d;
                }
            }
        };
        let (n, nb) = (self.spheres.len(), self.bodies.len());
        suffix(&self.rho_by_joint, n, &mut out.spheres);
        suffix(&self.moved_by_joint, nb, &mut out.bodies);
        let (spheres, bodies) = (&out.spheres, &out.bodies);
        let levers = &mut out.levers;
        levers.sphere.clear();
        levers.sphere.extend_from_slice(&spheres[..n]);
        self.bodies_levers(levers, |b| bodies[b]);
        // A sphere that does not move has no lever: its clearance covers any span.
        out.inverse.clear();
        out.inverse.extend(levers.sphere.iter().map(|l| if *l > 0.0 { 1.0 / l } else { f64::INFINITY }));
        out.pairs_ready = false;
    }

    /// The self pairs' table of [`CollisionModel::motion_levers`], from its sums.
    fn pair_levers(&self, out: &mut MotionLevers) {
        let (dof, n, nb) = (self.dof(), self.spheres.len(), self.bodies.len());
        let (spheres, bodies, dq) = (&out.spheres, &out.bodies, &out.dq);
        let table = &mut out.pairs;
        table.clear();
        for side in &self.sides {
            let body = &self.bodies[side.body];
            // How far a point 1 m from a sphere's centre moves farther than the centre.
            let start = table.len();
            let reach = match side.from {
                Some(c) => {
                    table.extend_from_slice(&spheres[c * n + body.spheres.start..c * n + body.spheres.end]);
                    bodies[c * nb + side.body]
                }
                None => {
                    let over = |table: &[f64], row: usize| side.joints.iter().map(|&k| table[row * dof + k] * dq[k]).sum::<f64>();
                    table.extend(body.spheres.clone().map(|s| over(&self.rho, s)));
                    over(&self.moved_by, side.body)
                }
            };
            let (mut bound, mut point) = (0.0_f64, 0.0_f64);
            for (lever, s) in table[start..].iter().zip(body.spheres.clone()) {
                bound = larger(bound, *lever);
                point = larger(point, lever + self.spheres[s].radius * reach);
            }
            table.push(bound);
            table.push(point);
        }
    }

    /// The sides of the self pairs (each once) and each pair's two.
    fn relate_pairs(&mut self, robot: &Robot) {
        let dof = self.dof();
        let mut sides: Vec<Side> = Vec::new();
        let mut pair_sides = Vec::new();
        for &[a, b] in &self.self_pairs {
            let (pa, pb) = (robot.path_to(self.bodies[a].link_id), robot.path_to(self.bodies[b].link_id));
            let common = pa.iter().zip(&pb).take_while(|(x, y)| x == y).count();
            // The planned joints that drive a tree joint below the common ancestor, either side.
            let mut below: Vec<usize> = pa[common..]
                .iter()
                .chain(&pb[common..])
                .filter_map(|&j| match self.values[j] {
                    Value::Planned { index, .. } => Some(index),
                    Value::Constant(_) => None,
                })
                .collect();
            below.sort_unstable();
            below.dedup();
            let ends = [a, b].map(|body| {
                // Of those, the ones that move this body at all (the others have no lever on it).
                let joints: Vec<usize> = below.iter().copied().filter(|&k| self.moved_by[body * dof + k] > 0.0).collect();
                match sides.iter().position(|s| s.body == body && s.joints == joints) {
                    Some(i) => i,
                    None => {
                        let start = sides.last().map_or(0, |s| s.end(self));
                        // The joints from the first of them on that move the body, when
                        // they are exactly those.
                        let first = joints.first().copied().unwrap_or(dof);
                        let from =
                            (first..dof).filter(|&k| self.moved_by[body * dof + k] > 0.0).eq(joints.iter().copied()).then_some(first);
                        sides.push(Side { body, joints, from, start });
                        sides.len() - 1
                    }
                }
            });
            pair_sides.push(ends.map(|i| {
                let side: &Side = &sides[i];
                side.start..side.start + self.bodies[side.body].spheres.len()
            }));
        }
        self.sides = sides;
        self.pair_sides = pair_sides;
    }

    /// Which pairs of bodies are checked, and which bodies stand on the floor.
    fn choose_pairs(&mut self, robot: &Robot, options: &ModelOptions) {
        let n = self.bodies.len();
        let mut candidates = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let (la, lb) = (self.bodies[a].link_id, self.bodies[b].link_id);
                if let Some(srdf) = &options.srdf {
                    let (na, nb) = (&self.bodies[a].link, &self.bodies[b].link);
                    if srdf.disabled.iter().any(|(x, y, _)| (x == na && y == nb) || (x == nb && y == na)) {
                        self.skipped_pairs.push(([a, b], PairReason::Srdf));
                    } else {
                        self.self_pairs.push([a, b]);
                    }
                    continue;
                }
                let adjacent = robot.joints.iter().any(|j| (j.parent == la && j.child == lb) || (j.parent == lb && j.child == la));
                if adjacent {
                    self.skipped_pairs.push(([a, b], PairReason::Adjacent));
                } else if !self.moves_between(robot, la, lb) {
                    self.skipped_pairs.push(([a, b], PairReason::Rigid));
                } else {
                    candidates.push([a, b]);
                }
            }
        }
        let mut hits = vec![0usize; candidates.len()];
        let mut floor = vec![0usize; n];
        let mut rng = rand::rngs::StdRng::seed_from_u64(options.seed);
        let mut scratch = self.scratch();
        let mut q = vec![0.0; self.dof()];
        for _ in 0..options.samples {
            for (k, v) in q.iter_mut().enumerate() {
                *v = rng.random_range(self.lower[k]..=self.upper[k]);
            }
            self.place(&q, &mut scratch);
            for (pair, hit) in candidates.iter().zip(hits.iter_mut()) {
                if scratch.bodies_touch(self, pair[0], pair[1]) {
                    *hit += 1;
                }
            }
            for (b, f) in floor.iter_mut().enumerate() {
                if self.bodies[b].spheres.clone().any(|s| scratch.world[s].z < scratch.radius[s]) {
                    *f += 1;
                }
            }
        }
        for (pair, hit) in candidates.into_iter().zip(hits) {
            if options.samples > 0 && hit == 0 {
                self.skipped_pairs.push((pair, PairReason::Never));
            } else if options.samples > 0 && hit == options.samples {
                self.skipped_pairs.push((pair, PairReason::Always));
            } else {
                self.self_pairs.push(pair);
            }
        }
        // A body that is not moved, or that touches the floor in every sample, stands on it.
        for (b, f) in floor.into_iter().enumerate() {
            self.on_floor[b] = f > 0 && (f == options.samples || !self.bodies[b].moves);
        }
    }

    /// What the cache keeps of this model.
    fn derived(&self) -> Derived {
        Derived {
            bodies: self
                .bodies
                .iter()
                .map(|b| {
                    let spheres = self.spheres[b.spheres.clone()]
                        .iter()
                        .map(|s| [s.center.x, s.center.y, s.center.z, s.radius].map(f64::to_bits))
                        .collect();
                    (b.link.clone(), spheres)
                })
                .collect(),
            self_pairs: self.self_pairs.clone(),
            skipped_pairs: self.skipped_pairs.clone(),
            on_floor: self.on_floor.clone(),
        }
    }

    /// Whether its spheres and pairs were read from the cache ([`ModelOptions::cache_dir`])
    /// rather than made.
    pub fn from_cache(&self) -> bool {
        self.from_cache
    }

    /// Whether a planned joint lies on the tree path between two links.
    fn moves_between(&self, robot: &Robot, a: LinkId, b: LinkId) -> bool {
        let (pa, pb) = (robot.path_to(a), robot.path_to(b));
        let common = pa.iter().zip(&pb).take_while(|(x, y)| x == y).count();
        pa[common..].iter().chain(&pb[common..]).any(|&j| matches!(self.values[j], Value::Planned { .. }))
    }

    /// The robot's name.
    pub fn robot(&self) -> &str {
        &self.robot
    }

    /// The robot as loaded.
    pub fn robot_model(&self) -> &Robot {
        &self.robot_model
    }

    /// Number of planned joints.
    pub fn dof(&self) -> usize {
        self.names.len()
    }

    /// The planned joints, root to tip.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// Lower and upper limits of joint `k`, rad or m (a continuous joint: −π and π).
    pub fn limits(&self, k: usize) -> (f64, f64) {
        (self.lower[k], self.upper[k])
    }

    /// Whether joint `k` is continuous (its limits are only where sampling looks).
    pub fn is_continuous(&self, k: usize) -> bool {
        self.continuous[k]
    }

    /// The planned chain (for FK and IK).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The bodies (links with collision geometry).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Every sphere, in its link's frame ([`Body::spheres`] says whose).
    pub fn spheres(&self) -> &[Sphere] {
        &self.spheres
    }

    /// Pairs of links checked against each other, by name.
    pub fn checked_pairs(&self) -> Vec<(&str, &str)> {
        self.self_pairs.iter().map(|[a, b]| (self.bodies[*a].link.as_str(), self.bodies[*b].link.as_str())).collect()
    }

    /// Pairs of links not checked, by name, with why.
    pub fn skipped_pairs(&self) -> Vec<(&str, &str, PairReason)> {
        self.skipped_pairs.iter().map(|([a, b], r)| (self.bodies[*a].link.as_str(), self.bodies[*b].link.as_str(), *r)).collect()
    }

    /// Whether body `b` stands on the floor (it is not checked against it).
    pub fn on_floor(&self, b: usize) -> bool {
        self.on_floor[b]
    }

    /// How far the arm's points move at most per unit of joint-space (Euclidean) distance.
    pub(crate) fn levers(&self) -> &Levers {
        &self.levers
    }

    /// Buffers for [`CollisionModel::place`].
    pub fn scratch(&self) -> Scratch {
        Scratch {
            poses: vec![Isometry3::identity(); self.robot_model.links.len()],
            world: vec![nalgebra::Vector3::zeros(); self.spheres.len()],
            radius: self.spheres.iter().map(|s| s.radius).collect(),
            centres: vec![nalgebra::Vector3::zeros(); self.bodies.len()],
            lanes: LaneScratch {
                poses: vec![LanePose::identity(); self.robot_model.links.len()],
                world: vec![LaneVector::ZERO; self.spheres.len()],
                centres: vec![LaneVector::ZERO; self.bodies.len()],
                placed: vec![0; self.bodies.len()],
                generation: 0,
            },
            near: Default::default(),
            work: Default::default(),
        }
    }

    /// [`CollisionModel::place`] for [`lanes::LANES`] configurations at once: `q[k]` holds
    /// joint k's value in each lane. Into `lanes`: every link's pose and every body's bound's
    /// centre; a body's spheres are placed when they are first asked for
    /// ([`CollisionModel::place_spheres_lanes`]): most bodies are far from everything, and
    /// their bounds say so.
    pub(crate) fn place_lanes(&self, q: &[lanes::L], s: &mut LaneScratch) {
        for j in &self.lane_joints {
            // A link's pose is written where it is kept (a pose is 12 lanes: no copies).
            let (parent, child) = match j.parent < j.child {
                true => {
                    let (before, from) = s.poses.split_at_mut(j.child);
                    (&before[j.parent], &mut from[0])
                }
                false => {
                    let (before, from) = s.poses.split_at_mut(j.parent);
                    (&from[0], &mut before[j.child])
                }
            };
            parent.then_into(&j.origin, child);
            match &j.motion {
                LaneMotion::Still => {}
                LaneMotion::Turn { index, multiplier, offset, axis } => {
                    let (sin, cos) = (q[*index] * *multiplier + *offset).sin_cos();
                    child.turn(axis, cos, sin);
                }
                LaneMotion::Slide { index, multiplier, offset, axis } => child.slide(axis, q[*index] * *multiplier + *offset),
            }
        }
        for (b, body) in self.bodies.iter().enumerate() {
            s.centres[b] = s.poses[body.link_id].apply(&body.bound.center);
        }
        s.generation += 1;
    }

    /// Body `b`'s spheres in `lanes.world`, placed where [`CollisionModel::place_lanes`] last
    /// put its link (once per placing).
    #[inline]
    pub(crate) fn place_spheres_lanes(&self, b: usize, s: &mut LaneScratch) {
        if s.placed[b] != s.generation {
            let body = &self.bodies[b];
            let pose = &s.poses[body.link_id];
            let at = body.spheres.clone();
            for (w, sphere) in s.world[at.clone()].iter_mut().zip(&self.spheres[at]) {
                *w = pose.apply(&sphere.center);
            }
            s.placed[b] = s.generation;
        }
    }

    /// Puts the arm at `q` (the planned joints, root to tip): every link's pose and every
    /// sphere's centre in the root frame, into `scratch`.
    pub fn place(&self, q: &[f64], scratch: &mut Scratch) {
        let robot = &self.robot_model;
        for &j in &self.order {
            let joint = &robot.joints[j];
            let v = match self.values[j] {
                Value::Planned { index, multiplier, offset } => q[index] * multiplier + offset,
                Value::Constant(v) => v,
            };
            scratch.poses[joint.child] = scratch.poses[joint.parent] * joint.transform(v);
        }
        for (b, body) in self.bodies.iter().enumerate() {
            let pose = &scratch.poses[body.link_id];
            for s in body.spheres.clone() {
                scratch.world[s] = (pose * Point3::from(self.spheres[s].center)).coords;
            }
            scratch.centres[b] = (pose * Point3::from(body.bound.center)).coords;
        }
    }

    /// Every link's pose at `q`, in the root frame, by link index.
    pub fn link_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut scratch = self.scratch();
        self.place(q, &mut scratch);
        scratch.poses
    }
}

/// Where the arm's links and spheres are, for one configuration.
#[derive(Debug, Clone)]
pub struct Scratch {
    /// Per link, its pose in the root frame.
    pub poses: Vec<Isometry3<f64>>,
    /// Per sphere, its centre in the root frame, m.
    pub world: Vec<nalgebra::Vector3<f64>>,
    /// Per sphere, its radius, m.
    pub radius: Vec<f64>,
    /// Per body, the centre of its bound in the root frame.
    pub centres: Vec<nalgebra::Vector3<f64>>,
    /// The same for several configurations at once ([`CollisionModel::place_lanes`]).
    pub(crate) lanes: LaneScratch,
    /// The pairs its check still looks at.
    pub(crate) near: crate::check::NearPairs,
    /// The buffers of a motion's check: its levers and the rest.
    pub(crate) work: crate::check::MotionWork,
}

/// Where the arm's links and spheres are, for [`lanes::LANES`] configurations at once.
#[derive(Debug, Clone)]
pub(crate) struct LaneScratch {
    /// Per link, its pose in the root frame.
    pub poses: Vec<LanePose>,
    /// Per sphere, its centre in the root frame, m.
    pub world: Vec<LaneVector>,
    /// Per body, the centre of its bound in the root frame.
    pub centres: Vec<LaneVector>,
    /// Per body, the placing its spheres in `world` are from.
    placed: Vec<u64>,
    /// How many times the lanes were placed.
    generation: u64,
}

/// How far the arm's points can move at most, m per unit of some measure of motion (a
/// joint-space distance, or a motion's parameter): what a sphere grows by to hold the arm
/// everywhere within that much motion.
#[derive(Debug, Clone, Default)]
pub(crate) struct Levers {
    /// Per sphere: its centre.
    pub sphere: Vec<f64>,
    /// Per body: the largest of its spheres' (its bound grows by it).
    pub bound: Vec<f64>,
    /// Per body: any point of its geometry (not only the spheres' centres).
    pub point: Vec<f64>,
}

impl Levers {
    /// The largest of any point's: how far the arm's farthest-moving point can go.
    pub(crate) fn max(&self) -> f64 {
        self.point.iter().copied().fold(0.0, f64::max)
    }
}

/// A straight motion's levers ([`CollisionModel::motion_levers`]), with the buffers they are
/// summed in.
#[derive(Debug, Clone, Default)]
pub(crate) struct MotionLevers {
    /// In the root frame, m per unit of the motion's parameter.
    pub levers: Levers,
    /// Per sphere, one over its lever (infinite for a sphere the motion does not move).
    pub inverse: Vec<f64>,
    /// The self pairs' sides' levers, as [`PairLevers::of_pair`] reads them, once built.
    pairs: Vec<f64>,
    pairs_ready: bool,
    /// |b_k − a_k| per planned joint.
    dq: Vec<f64>,
    /// Per sphere, then per body: the sums from each joint on.
    spheres: Vec<f64>,
    bodies: Vec<f64>,
}

impl MotionLevers {
    /// The self pairs' sides' levers, as [`PairLevers::of_pair`] reads them: built on first
    /// asking, after [`CollisionModel::motion_levers`].
    pub(crate) fn pairs(&mut self, model: &CollisionModel) -> &[f64] {
        self.with_pairs(model).1
    }

    /// The root frame's levers and the self pairs' ([`MotionLevers::pairs`]).
    pub(crate) fn with_pairs(&mut self, model: &CollisionModel) -> (&Levers, &[f64]) {
        if !self.pairs_ready {
            model.pair_levers(self);
            self.pairs_ready = true;
        }
        (&self.levers, &self.pairs)
    }
}

impl Scratch {
    /// Whether two placed bodies' spheres overlap.
    pub(crate) fn bodies_touch(&self, model: &CollisionModel, a: usize, b: usize) -> bool {
        self.bodies_touch_within(model, a, b, 0.0, &PairLevers::of_bodies(model.levers(), model, a, b))
    }

    /// Whether two placed bodies' spheres overlap when each grows by `delta` times its lever:
    /// whether they may touch anywhere within `delta` of motion from here (as `levers` measure it).
    pub(crate) fn bodies_touch_within(&self, model: &CollisionModel, a: usize, b: usize, delta: f64, levers: &PairLevers<'_>) -> bool {
        let (ba, bb) = (&model.bodies[a], &model.bodies[b]);
        let reach = ba.bound.radius + bb.bound.radius + delta * (levers.bound[0] + levers.bound[1]);
        if (self.centres[a] - self.centres[b]).norm_squared() > reach * reach {
            return false;
        }
        // Each of a's spheres against b's bound first (b's grown spheres lie inside its grown
        // bound): most of a's spheres are far from most of b.
        let rb = bb.bound.radius + delta * levers.bound[1];
        let spheres_touch = ba.spheres.clone().zip(levers.a).any(|(i, li)| {
            let reach = self.radius[i] + delta * li + rb;
            if (self.world[i] - self.centres[b]).norm_squared() > reach * reach {
                return false;
            }
            bb.spheres.clone().zip(levers.b).any(|(k, lk)| {
                let r = self.radius[i] + self.radius[k] + delta * (li + lk);
                (self.world[i] - self.world[k]).norm_squared() < r * r
            })
        });
        // The spheres hold the geometry: when they miss, so does it; when they touch, the
        // geometry says (its distance against how far the two may move within `delta`).
        spheres_touch && {
            let other = bb.exact.placed(&self.poses[bb.link_id]);
            ba.exact.near(&self.poses[ba.link_id], &other, delta * (levers.point[0] + levers.point[1]))
        }
    }
}

/// A body of a self pair, and the planned joints that move it relative to the other body.
#[derive(Debug, Clone)]
struct Side {
    body: usize,
    joints: Vec<usize>,
    /// `Some(c)` when `joints` are every joint from c on that moves `body`.
    from: Option<usize>,
    /// Where its levers start in the pair table of [`CollisionModel::motion_levers`].
    start: usize,
}

impl Side {
    /// Where the next side's levers start: after this one's spheres', its bound's and its
    /// points'.
    fn end(&self, model: &CollisionModel) -> usize {
        self.start + model.bodies[self.body].spheres.len() + 2
    }
}

/// The levers of a pair of bodies (m per unit of some measure of motion): its first body's
/// spheres, its second's, each body's bound, and each body's for any point of its geometry.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PairLevers<'a> {
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub bound: [f64; 2],
    pub point: [f64; 2],
}

impl<'a> PairLevers<'a> {
    /// Each body's own levers, as they move in the root frame (a bound for any pair).
    pub(crate) fn of_bodies(levers: &'a Levers, model: &CollisionModel, a: usize, b: usize) -> PairLevers<'a> {
        let (ba, bb) = (&model.bodies[a], &model.bodies[b]);
        PairLevers {
            a: &levers.sphere[ba.spheres.clone()],
            b: &levers.sphere[bb.spheres.clone()],
            bound: [levers.bound[a], levers.bound[b]],
            point: [levers.point[a], levers.point[b]],
        }
    }

    /// Self pair `p`'s, from the pair table of [`CollisionModel::motion_levers`].
    #[inline(always)]
    pub(crate) fn of_pair(table: &'a [f64], model: &CollisionModel, p: usize) -> PairLevers<'a> {
        let [a, b] = &model.pair_sides[p];
        PairLevers {
            a: &table[a.clone()],
            b: &table[b.clone()],
            bound: [table[a.end], table[b.end]],
            point: [table[a.end + 1], table[b.end + 1]],
        }
    }
}

/// The larger of two levers (finite, never NaN): `f64::max` without its NaN rule, so that the
/// compiler takes one instruction for it.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// The `count` rows of `n` values each of a table kept row after row (none empty when `n` is 0).
fn rows(table: &[f64], n: usize, count: usize) -> impl Iterator<Item = &[f64]> {
    (0..count).map(move |i| &table[i * n..(i + 1) * n])
}

/// A sphere around spheres (the centre of their box).
fn bound(spheres: &[Sphere]) -> Sphere {
    if spheres.is_empty() {
        return Sphere { center: nalgebra::Vector3::zeros(), radius: 0.0 };
    }
    let (lo, hi) =
        spheres.iter().fold((nalgebra::Vector3::repeat(f64::INFINITY), nalgebra::Vector3::repeat(f64::NEG_INFINITY)), |(lo, hi), s| {
            (lo.inf(&s.center.add_scalar(-s.radius)), hi.sup(&s.center.add_scalar(s.radius)))
        });
    let center = (lo + hi) / 2.0;
    Sphere { center, radius: spheres.iter().map(|s| (s.center - center).norm() + s.radius).fold(0.0, f64::max) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::LANES;
    use rand::{Rng, SeedableRng};

    /// Along random motions of the UR5, every sphere's centre stays within its motion lever
    /// times the fraction of the motion from where it started, and the motion's levers never
    /// exceed the Euclidean ones times the motion's length.
    #[test]
    fn no_sphere_moves_farther_than_its_motion_lever_says() {
        let robot = Robot::builtin("ur5").unwrap();
        let options = ModelOptions { samples: 0, cache_dir: None, ..Default::default() };
        let model = CollisionModel::new(&robot, &options).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let (mut at_a, mut at_t) = (model.scratch(), model.scratch());
        for _ in 0..200 {
            let a: Vec<f64> = (0..model.dof()).map(|k| rng.random_range(model.lower[k]..=model.upper[k])).collect();
            // Mostly one or two joints, as a shortcut or a wrist motion moves them.
            let b: Vec<f64> = a.iter().map(|x| if rng.random_bool(0.3) { x + rng.random_range(-1.0..1.0) } else { *x }).collect();
            let mut motion = MotionLevers::default();
            model.motion_levers(&a, &b, &mut motion);
            let levers = &motion.levers;
            let length = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
            for (m, e) in levers.sphere.iter().zip(&model.levers().sphere) {
                assert!(*m <= e * length + 1e-12, "{m} > {e} × {length}");
            }
            model.place(&a, &mut at_a);
            for k in 1..=10 {
                let t = k as f64 / 10.0;
                let q: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + (y - x) * t).collect();
                model.place(&q, &mut at_t);
                for s in 0..model.spheres().len() {
                    let moved = (at_t.world[s] - at_a.world[s]).norm();
                    assert!(moved <= levers.sphere[s] * t + 1e-9, "sphere {s} moved {moved} m, its lever allows {}", levers.sphere[s] * t);
                }
            }
        }
    }

    /// Along random motions of the UR5, the distance between a sphere of one body of a self
    /// pair and a sphere of the other changes by no more than their two pair levers allow; and
    /// a turn of the base alone moves no two links above it relative to each other.
    #[test]
    fn no_self_pair_closes_faster_than_its_pair_levers_say() {
        let robot = Robot::builtin("ur5").unwrap();
        let options = ModelOptions { samples: 0, cache_dir: None, ..Default::default() };
        let model = CollisionModel::new(&robot, &options).unwrap();
        assert!(!model.self_pairs.is_empty());
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let (mut at_a, mut at_t) = (model.scratch(), model.scratch());
        let distance = |s: &Scratch, i: usize, k: usize| (s.world[i] - s.world[k]).norm();
        for _ in 0..200 {
            let a: Vec<f64> = (0..model.dof()).map(|k| rng.random_range(model.lower[k]..=model.upper[k])).collect();
            let b: Vec<f64> = a.iter().map(|x| if rng.random_bool(0.4) { x + rng.random_range(-1.0..1.0) } else { *x }).collect();
            let mut motion = MotionLevers::default();
            model.motion_levers(&a, &b, &mut motion);
            let levers = motion.pairs(&model).to_vec();
            model.place(&a, &mut at_a);
            for step in 1..=10 {
                let t = step as f64 / 10.0;
                let q: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + (y - x) * t).collect();
                model.place(&q, &mut at_t);
                for (p, &[x, y]) in model.self_pairs.iter().enumerate() {
                    let pair = PairLevers::of_pair(&levers, &model, p);
                    for (i, li) in model.bodies[x].spheres.clone().zip(pair.a) {
                        for (k, lk) in model.bodies[y].spheres.clone().zip(pair.b) {
                            let change = (distance(&at_t, i, k) - distance(&at_a, i, k)).abs();
                            let allowed = (li + lk) * t;
                            assert!(change <= allowed + 1e-9, "spheres {i} and {k} of pair {p}: {change} m, levers allow {allowed}");
                        }
                    }
                }
            }
        }
        // The base joint alone: only pairs with the base link itself have levers.
        let mut b = vec![0.0; model.dof()];
        b[0] = 1.0;
        let mut motion = MotionLevers::default();
        model.motion_levers(&vec![0.0; model.dof()], &b, &mut motion);
        let levers = motion.pairs(&model).to_vec();
        for (p, &[x, y]) in model.self_pairs.iter().enumerate() {
            let pair = PairLevers::of_pair(&levers, &model, p);
            let moving = pair.a.iter().chain(pair.b).chain(&pair.bound).chain(&pair.point).any(|l| *l > 0.0);
            let with_base = [x, y].iter().any(|&body| !model.bodies[body].moves);
            assert_eq!(moving, with_base, "{} and {}", model.bodies[x].link, model.bodies[y].link);
        }
    }

    /// Eight configurations placed at once in the lanes put every sphere and every body's bound
    /// where placing each alone does, on every built-in arm and the Gen3-class fixture (its
    /// fixed joints folded into the joints below them, links that carry no body left out).
    #[test]
    fn the_lanes_place_every_sphere_where_placing_each_configuration_alone_does() {
        let fixture = Robot::load(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/gen3_class.urdf")).unwrap();
        let robots = ["arm_model", "ur5", "panda"].map(|name| Robot::builtin(name).unwrap());
        let mut rng = rand::rngs::StdRng::seed_from_u64(13);
        for robot in robots.iter().chain([&fixture]) {
            let options = ModelOptions { samples: 0, cache_dir: None, ..Default::default() };
            let model = CollisionModel::new(robot, &options).unwrap();
            assert!(model.lane_joints.len() < robot.joints.len(), "{}: its tool link, which carries no body, is not placed", robot.name);
            let (mut lanes, mut one) = (model.scratch(), model.scratch());
            for _ in 0..20 {
                let q: Vec<[f64; LANES]> = (0..model.dof())
                    .map(|k| std::array::from_fn(|_| rng.random_range(model.lower[k].max(-4.0)..=model.upper[k].min(4.0))))
                    .collect();
                let q_lanes: Vec<lanes::L> = q.iter().map(|v| lanes::L::from(*v)).collect();
                model.place_lanes(&q_lanes, &mut lanes.lanes);
                for b in 0..model.bodies.len() {
                    model.place_spheres_lanes(b, &mut lanes.lanes);
                }
                for k in 0..LANES {
                    let at: Vec<f64> = q.iter().map(|v| v[k]).collect();
                    model.place(&at, &mut one);
                    for (i, want) in one.world.iter().enumerate() {
                        let got = lanes.lanes.world[i].lane(k);
                        assert!((got - want).norm() < 1e-12, "{}: sphere {i} lane {k}: {got:?}, alone {want:?}", robot.name);
                    }
                    for (b, want) in one.centres.iter().enumerate() {
                        let got = lanes.lanes.centres[b].lane(k);
                        assert!((got - want).norm() < 1e-12, "{}: body {b} lane {k}: {got:?}, alone {want:?}", robot.name);
                    }
                }
            }
        }
    }

    /// A serial arm's sides read their levers from the per-sphere sums of the joints from
    /// theirs on; summed over each side's own joints instead, the table is the same.
    #[test]
    fn a_serial_arms_pair_levers_from_its_sums_are_those_over_each_sides_joints() {
        let robot = Robot::builtin("panda").unwrap();
        let options = ModelOptions { samples: 0, cache_dir: None, ..Default::default() };
        let model = CollisionModel::new(&robot, &options).unwrap();
        assert!(model.sides.iter().all(|s| s.from.is_some()), "every side of a serial arm is a suffix of its joints");
        let mut summed = model.clone();
        summed.sides.iter_mut().for_each(|s| s.from = None);
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for _ in 0..50 {
            let a: Vec<f64> = (0..model.dof()).map(|k| rng.random_range(model.lower[k]..=model.upper[k])).collect();
            let b: Vec<f64> = (0..model.dof()).map(|k| rng.random_range(model.lower[k]..=model.upper[k])).collect();
            let (mut from_sums, mut over_joints) = (MotionLevers::default(), MotionLevers::default());
            model.motion_levers(&a, &b, &mut from_sums);
            summed.motion_levers(&a, &b, &mut over_joints);
            for (x, y) in from_sums.pairs(&model).iter().zip(over_joints.pairs(&summed)) {
                assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} from the sums, {y} summed");
            }
        }
    }
}
