use nalgebra::{Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};

use braco_robot::{JointKind, Robot};

use crate::{JointOrderError, KinematicsError};

/// Chains up to this many joints compute their Jacobian in one pass with a stack buffer.
pub(crate) const MAX_STACK_DOF: usize = 16;

/// How a chain joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChainJointKind {
    /// Rotation about the axis (revolute or continuous).
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// One movable joint of a chain.
#[derive(Debug, Clone)]
pub struct ChainJoint {
    /// The URDF joint name.
    pub name: String,
    /// Rotation or translation.
    pub kind: ChainJointKind,
    /// Pose of this joint's frame in the previous joint's moved frame (fixed joints between
    /// them folded in; the first is in the robot's root frame).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// rad or m; −∞ and +∞ for continuous joints.
    pub lower: f64,
    /// rad or m.
    pub upper: f64,
    /// Whether the joint is continuous (no limits; angles wrap).
    pub continuous: bool,
    /// rad/s or m/s, the URDF's `<limit velocity>`; +∞ where it gives none (0 or missing).
    pub velocity: f64,
}

/// The movable joints from a robot's root to a tip link: a serial chain.
///
/// Built once from a [`Robot`]; evaluating it does not allocate. The chain is a newtype
/// that guarantees its invariant (only 1-DOF joints, no mimic), so the solvers do not
/// re-check it.
#[derive(Debug, Clone)]
pub struct Chain {
    joints: Vec<ChainJoint>,
    /// Per joint, its origin with the motion folded in (see [`JointMove`]).
    moves: Vec<JointMove>,
    /// Per joint, the weight [`crate::ik::motion`] gives it: 1/velocity limit, s/rad or
    /// s/m (1 where the URDF gives none).
    motion_weights: Vec<f64>,
    /// Tip link frame in the last joint's moved frame.
    tip: Isometry3<f64>,
    tip_name: String,
    root_name: String,
}

impl Chain {
    /// The chain from the root to `tip` (none: the robot's end effector).
    pub fn new(robot: &Robot, tip: Option<&str>) -> Result<Chain, KinematicsError> {
        let tip_id = match tip {
            Some(name) => robot.link_id(name).ok_or_else(|| KinematicsError::UnknownLink {
                link: name.into(),
                robot: robot.name.clone(),
                known: robot.links.iter().map(|l| l.name.as_str()).collect::<Vec<_>>().join(", "),
            })?,
            None => robot.end_effector(),
        };
        let mut joints = Vec::new();
        let mut pending = Isometry3::identity();
        for j in robot.path_to(tip_id) {
            let joint = &robot.joints[j];
            let kind = match joint.kind {
                JointKind::Fixed => {
                    pending *= joint.origin;
                    continue;
                }
                _ if joint.mimic.is_some() => {
                    return Err(KinematicsError::UnsupportedJoint { joint: joint.name.clone(), kind: "a mimic joint" })
                }
                JointKind::Revolute | JointKind::Continuous => ChainJointKind::Revolute,
                JointKind::Prismatic => ChainJointKind::Prismatic,
                other => return Err(KinematicsError::UnsupportedJoint { joint: joint.name.clone(), kind: other.as_str() }),
            };
            joints.push(ChainJoint {
                name: joint.name.clone(),
                kind,
                origin: pending * joint.origin,
                axis: joint.axis.into_inner(),
                lower: joint.limits.lower,
                upper: joint.limits.upper,
                continuous: joint.kind == JointKind::Continuous,
                velocity: if joint.limits.velocity > 0.0 { joint.limits.velocity } else { f64::INFINITY },
            });
            pending = Isometry3::identity();
        }
        let moves = joints.iter().map(JointMove::new).collect();
        let motion_weights = joints.iter().map(|j| if j.velocity.is_finite() { 1.0 / j.velocity } else { 1.0 }).collect();
        Ok(Chain {
            joints,
            moves,
            motion_weights,
            tip: pending,
            tip_name: robot.links[tip_id].name.clone(),
            root_name: robot.links[robot.root].name.clone(),
        })
    }

    /// Number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, root to tip.
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// Each joint's weight in [`crate::ik::motion`]: the inverse of its velocity limit
    /// (s/rad or s/m), 1 where the URDF gives none.
    pub fn motion_weights(&self) -> &[f64] {
        &self.motion_weights
    }

    /// Joint names, root to tip.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The tip link's name.
    pub fn tip_name(&self) -> &str {
        &self.tip_name
    }

    /// The root link's name (the frame poses are given in).
    pub fn root_name(&self) -> &str {
        &self.root_name
    }

    /// The tip frame in the last joint's frame.
    pub fn tip_offset(&self) -> &Isometry3<f64> {
        &self.tip
    }

    /// Checks a joint vector: right length, finite values.
    pub fn check(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() != self.joints.len() {
            return Err(KinematicsError::WrongLength { expected: self.joints.len(), got: q.len(), names: self.joint_names().join(", ") });
        }
        if let Some((j, v)) = self.joints.iter().zip(q).find(|(_, v)| !v.is_finite()) {
            return Err(KinematicsError::NotFinite { joint: j.name.clone(), value: *v });
        }
        Ok(())
    }

    /// Whether `q` is inside every joint's limits (with a tolerance `tol`).
    pub fn within_limits(&self, q: &[f64], tol: f64) -> bool {
        self.joints.iter().zip(q).all(|(j, v)| *v >= j.lower - tol && *v <= j.upper + tol)
    }

    /// The tip pose in the root frame, checked: one value per chain joint (rad or m), each
    /// finite.
    ///
    /// ```
    /// use braco_kinematics::Chain;
    /// let robot = braco_robot::Robot::builtin("arm_model").unwrap();
    /// let chain = Chain::new(&robot, None).unwrap();
    /// let tip = chain.fk(&[0.5, 0.3, -0.6]).unwrap();
    /// println!("the tip is at {:?} m", tip.translation.vector);
    /// assert!(chain.fk(&[0.5, 0.3]).is_err(), "three joints, three values");
    /// ```
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>, KinematicsError> {
        self.check(q)?;
        Ok(self.fk_unchecked(q))
    }

    /// The tip pose in the root frame; `q` must have [`Chain::dof`] finite values.
    #[inline]
    pub fn fk_unchecked(&self, q: &[f64]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for (m, &v) in self.moves.iter().zip(q) {
            t *= m.at(v);
        }
        t * self.tip
    }

    /// The geometric Jacobian at the tip, in the root frame: rows are linear velocity
    /// (m/s) then angular velocity (rad/s), per unit joint velocity. `out` must be 6 × dof.
    pub fn jacobian_into(&self, q: &[f64], out: &mut Matrix6xX<f64>) {
        if self.joints.len() > MAX_STACK_DOF {
            return self.jacobian_long(q, out);
        }
        // One pass: joint axes and origins into a stack buffer, then the columns.
        let mut axes = [(Vector3::zeros(), Vector3::zeros()); MAX_STACK_DOF];
        // A joint's axis is the same before and after its own motion, and so is a revolute
        // joint's origin (a prismatic column does not use it): the frame after serves.
        let mut t = Isometry3::identity();
        for (k, ((j, m), &v)) in self.joints.iter().zip(&self.moves).zip(q).enumerate() {
            t *= m.at(v);
            axes[k] = (t.rotation * j.axis, t.translation.vector);
        }
        let tip = (t * self.tip).translation.vector;
        for (k, j) in self.joints.iter().enumerate() {
            let (z, p) = axes[k];
            set_column(out, k, j.kind, &z, &p, &tip);
        }
    }

    /// Two passes, no buffer: for chains longer than [`MAX_STACK_DOF`].
    fn jacobian_long(&self, q: &[f64], out: &mut Matrix6xX<f64>) {
        let tip = self.fk_unchecked(q).translation.vector;
        let mut t = Isometry3::identity();
        for (k, ((j, m), &v)) in self.joints.iter().zip(&self.moves).zip(q).enumerate() {
            t *= m.at(v);
            set_column(out, k, j.kind, &(t.rotation * j.axis), &t.translation.vector, &tip);
        }
    }

    /// The geometric Jacobian (allocates; see [`Chain::jacobian_into`]).
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX<f64>, KinematicsError> {
        self.check(q)?;
        let mut j = Matrix6xX::zeros(self.dof());
        self.jacobian_into(q, &mut j);
        Ok(j)
    }

    /// Yoshikawa's manipulability `sqrt(det(J Jᵀ))` of the position rows (m³ per rad³ for a
    /// 3-DOF arm); 0 at a singularity.
    pub fn manipulability(&self, q: &[f64]) -> Result<f64, KinematicsError> {
        let j = self.jacobian(q)?;
        let jv = j.fixed_rows::<3>(0);
        Ok((jv * jv.transpose()).determinant().max(0.0).sqrt())
    }

    /// A goal's joint values in the chain's order, by name (`JointGoal.name`); without
    /// names, the values as they are, one per chain joint. Every chain joint must be named
    /// once; a name outside the chain is an error.
    pub fn order(&self, names: &[String], values: &[f64]) -> Result<Vec<f64>, JointOrderError> {
        let expected = self.joint_names();
        if names.is_empty() {
            if values.len() != expected.len() {
                return Err(JointOrderError::WrongCount { expected: expected.len(), names: expected.join(", "), got: values.len() });
            }
            return Ok(values.to_vec());
        }
        if names.len() != values.len() {
            return Err(JointOrderError::NamesAndValues { names: names.len(), values: values.len(), what: "positions" });
        }
        let mut q = vec![f64::NAN; expected.len()];
        for (n, v) in names.iter().zip(values) {
            let i = expected
                .iter()
                .position(|e| e == n)
                .ok_or_else(|| JointOrderError::UnknownJoint { joint: n.clone(), known: expected.join(", ") })?;
            q[i] = *v;
        }
        if let Some(i) = q.iter().position(|v| v.is_nan()) {
            return Err(JointOrderError::Missing { joint: expected[i].clone(), from: "goal" });
        }
        Ok(q)
    }

    /// The chain's joint values from a joint state (`joint_states`, `hardware/state`), by
    /// name: joints outside the chain (a gripper's fingers, mimic joints) are skipped; a
    /// chain joint missing is an error. Without names, the values are taken in chain order.
    ///
    /// ```
    /// # let robot = braco_robot::Robot::builtin("arm_model").unwrap();
    /// # let chain = braco_kinematics::Chain::new(&robot, None).unwrap();
    /// let mut names = chain.joint_names();
    /// names.reverse();
    /// names.push("a_finger".into());
    /// let q = chain.state_of(&names, &[3.0, 2.0, 1.0, 0.04]).unwrap();
    /// assert_eq!(q, [1.0, 2.0, 3.0]);
    /// ```
    pub fn state_of(&self, names: &[String], values: &[f64]) -> Result<Vec<f64>, JointOrderError> {
        if names.is_empty() {
            return self.order(names, values);
        }
        if names.len() != values.len() {
            return Err(JointOrderError::NamesAndValues { names: names.len(), values: values.len(), what: "values" });
        }
        self.joints
            .iter()
            .map(|j| {
                names
                    .iter()
                    .position(|n| *n == j.name)
                    .map(|i| values[i])
                    .ok_or_else(|| JointOrderError::Missing { joint: j.name.clone(), from: "joint state" })
            })
            .collect()
    }

    /// Mid-range of each joint's limits ([−π, π] → 0 for continuous joints): the nominal seed.
    pub fn mid_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| if j.lower.is_finite() && j.upper.is_finite() { 0.5 * (j.lower + j.upper) } else { 0.0 }).collect()
    }
}

/// Column `k` of the geometric Jacobian for a joint with world axis `z` through `p`.
#[inline]
fn set_column(out: &mut Matrix6xX<f64>, k: usize, kind: ChainJointKind, z: &Vector3<f64>, p: &Vector3<f64>, tip: &Vector3<f64>) {
    let mut col = out.column_mut(k);
    match kind {
        ChainJointKind::Revolute => {
            col.fixed_rows_mut::<3>(0).copy_from(&z.cross(&(tip - p)));
            col.fixed_rows_mut::<3>(3).copy_from(z);
        }
        ChainJointKind::Prismatic => {
            col.fixed_rows_mut::<3>(0).copy_from(z);
            col.fixed_rows_mut::<3>(3).fill(0.0);
        }
    }
}

/// A joint's `origin * motion(v)` with the constant parts multiplied out once: FK then
/// costs one isometry product per joint instead of two.
#[derive(Debug, Clone)]
struct JointMove {
    kind: ChainJointKind,
    origin: Isometry3<f64>,
    /// Revolute: origin.rotation ⊗ (0, axis), so that origin.rotation ⊗ (cos v/2 + sin v/2 · axis)
    /// = cos v/2 · origin.rotation + sin v/2 · turn.
    turn: Quaternion<f64>,
    /// Prismatic: the axis in the parent's frame, origin.rotation · axis.
    slide: Vector3<f64>,
}

impl JointMove {
    fn new(j: &ChainJoint) -> Self {
        let axis = Quaternion::from_imag(j.axis);
        JointMove { kind: j.kind, origin: j.origin, turn: j.origin.rotation.quaternion() * axis, slide: j.origin.rotation * j.axis }
    }

    /// The joint's frame after its motion `v` (rad or m), in the parent's moved frame.
    #[inline]
    fn at(&self, v: f64) -> Isometry3<f64> {
        match self.kind {
            ChainJointKind::Revolute => {
                let (s, c) = (0.5 * v).sin_cos();
                let q = self.origin.rotation.quaternion() * c + self.turn * s;
                Isometry3::from_parts(self.origin.translation, UnitQuaternion::new_unchecked(q))
            }
            ChainJointKind::Prismatic => {
                Isometry3::from_parts(Translation3::from(self.origin.translation.vector + self.slide * v), self.origin.rotation)
            }
        }
    }
}
