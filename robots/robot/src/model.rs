//! The robot model: links and joints in a tree, in SI units.

use std::{path::PathBuf, sync::Arc};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::{
    mesh::{MeshFormat, MeshPart},
    GazeboRosControl, Ros2Control, Transmission, TriMesh,
};

/// Index of a link in [`Robot::links`].
pub type LinkId = usize;
/// Index of a joint in [`Robot::joints`].
pub type JointId = usize;

/// A robot: links joined by joints into a tree, as in its URDF.
#[derive(Debug, Clone)]
pub struct Robot {
    /// `<robot name>`.
    pub name: String,
    /// Where it came from: a file, or `builtin:<name>`.
    pub source: PathBuf,
    /// Links, in file order.
    pub links: Vec<Link>,
    /// Joints, in file order.
    pub joints: Vec<Joint>,
    /// The root link (the one that is no joint's child).
    pub root: LinkId,
    /// `<transmission>` elements.
    pub transmissions: Vec<Transmission>,
    /// The `gazebo_ros_control` plugin, if the file has one.
    pub gazebo_ros_control: Option<GazeboRosControl>,
    /// `<ros2_control>` blocks (ROS 2's hardware interface declaration), in file order.
    pub ros2_control: Vec<Ros2Control>,
    /// The expanded URDF text (after xacro).
    pub urdf: String,
    /// What is wrong but does not stop the robot from loading, each with what it stops
    /// ([`crate::Stops`]): meshes that cannot be read (drawn as boxes), open meshes,
    /// inertias that need a correction, and what stops only the simulator.
    pub warnings: Vec<crate::Problem>,
}

/// A link: a rigid body with its inertia and shapes.
#[derive(Debug, Clone)]
pub struct Link {
    /// `<link name>`.
    pub name: String,
    /// Mass properties; none for a massless frame (like a tool tip).
    pub inertial: Option<Inertial>,
    /// What it looks like.
    pub visuals: Vec<Shape>,
    /// What it collides as.
    pub collisions: Vec<Shape>,
    /// The joint whose child this link is (none for the root).
    pub parent_joint: Option<JointId>,
    /// Joints whose parent this link is.
    pub child_joints: Vec<JointId>,
}

/// Mass properties of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Centre of mass frame in the link frame (the inertia is expressed in it).
    pub origin: Isometry3<f64>,
    /// kg.
    pub mass: f64,
    /// kg·m², about the centre of mass, in the `origin` frame.
    pub inertia: Matrix3<f64>,
}

impl Inertial {
    /// How much the principal moments break the triangle inequality (each at most the sum
    /// of the other two), as a fraction of that sum: 0.08 for 8 %. None when they hold it.
    pub fn triangle_excess(&self) -> Option<f64> {
        let e = nalgebra::SymmetricEigen::new(self.inertia).eigenvalues;
        let (a, b, c) = (e[0], e[1], e[2]);
        let excess = [(c, a + b), (a, b + c), (b, a + c)].iter().map(|(big, sum)| (big - sum) / sum).fold(f64::NEG_INFINITY, f64::max);
        (excess > 1e-9).then_some(excess)
    }

    /// The inertia the simulator uses: as given where it is physical; where its principal
    /// moments break the triangle inequality, all three set to their mean, as MuJoCo's
    /// `balanceinertia` does (MuJoCo XML reference, `compiler/@balanceinertia`).
    pub fn balanced(&self) -> Matrix3<f64> {
        if self.triangle_excess().is_none() {
            return self.inertia;
        }
        Matrix3::identity() * (self.inertia.trace() / 3.0)
    }
}

/// A visual or collision shape.
#[derive(Debug, Clone)]
pub struct Shape {
    /// Pose in the link frame.
    pub origin: Isometry3<f64>,
    /// The geometry.
    pub geometry: Geometry,
    /// RGBA colour in [0, 1], if the URDF gives one.
    pub color: Option<[f64; 4]>,
}

/// URDF geometries. Mesh vertices are already scaled to metres.
#[derive(Debug, Clone)]
pub enum Geometry {
    /// Box with full side lengths, m.
    Box {
        /// m, along x, y, z.
        size: [f64; 3],
    },
    /// Cylinder along z, centred, m.
    Cylinder {
        /// m.
        radius: f64,
        /// m.
        length: f64,
    },
    /// Sphere, m.
    Sphere {
        /// m.
        radius: f64,
    },
    /// A triangle mesh, read from an STL, COLLADA or OBJ file.
    Mesh {
        /// The file as the URDF names it (`package://arm_model/meshes/link_00.stl`).
        uri: String,
        /// The file it resolved to.
        path: PathBuf,
        /// The `scale` attribute.
        scale: [f64; 3],
        /// Vertices in metres (scale applied), shared by every user.
        mesh: Arc<TriMesh>,
        /// Its triangles by material, with the file's colours (for the viewer).
        parts: Vec<MeshPart>,
        /// The file's format.
        format: MeshFormat,
    },
}

/// URDF joint types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotates about its axis, within limits.
    Revolute,
    /// Rotates about its axis, no limits.
    Continuous,
    /// Slides along its axis, within limits.
    Prismatic,
    /// Does not move.
    Fixed,
    /// Six degrees of freedom (not supported by the kinematics).
    Floating,
    /// Moves in a plane (not supported by the kinematics).
    Planar,
}

impl JointKind {
    /// Whether the joint has one degree of freedom that braco drives.
    pub fn is_movable(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic)
    }

    /// The URDF name.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Floating => "floating",
            JointKind::Planar => "planar",
        }
    }
}

/// `<limit>`: position, effort and velocity limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// rad or m (−∞ for a continuous joint).
    pub lower: f64,
    /// rad or m (+∞ for a continuous joint).
    pub upper: f64,
    /// N·m or N, the largest effort the actuator gives.
    pub effort: f64,
    /// rad/s or m/s.
    pub velocity: f64,
}

/// `<mimic>`: this joint follows another: `q = multiplier · q_other + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// The joint followed.
    pub joint: String,
    /// Dimensionless.
    pub multiplier: f64,
    /// rad or m.
    pub offset: f64,
}

/// A joint between a parent and a child link.
#[derive(Debug, Clone)]
pub struct Joint {
    /// `<joint name>`.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// Joint frame in the parent link frame (at zero position).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (continuous joints: infinite position limits).
    pub limits: Limits,
    /// N·m·s/rad (or N·s/m), viscous damping.
    pub damping: f64,
    /// N·m (or N), Coulomb friction.
    pub friction: f64,
    /// Mimic relation, if any.
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// The child frame in the parent frame at joint position `q` (rad or m).
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => self.origin * UnitQuaternion::from_axis_angle(&self.axis, q),
            JointKind::Prismatic => self.origin * Translation3::from(self.axis.into_inner() * q),
            _ => self.origin,
        }
    }
}

/// A joint name the robot does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no joint `{joint}` in robot `{robot}`; its joints are: {known}")]
pub struct UnknownJoint {
    /// The name asked for.
    pub joint: String,
    /// The robot.
    pub robot: String,
    /// Its movable joints.
    pub known: String,
}

impl Robot {
    /// A link's index by name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.links.iter().position(|l| l.name == name)
    }

    /// A joint's index by name.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// A joint by name, or an error that lists the joints there are.
    pub fn joint(&self, name: &str) -> Result<&Joint, UnknownJoint> {
        self.joint_id(name).map(|i| &self.joints[i]).ok_or_else(|| UnknownJoint {
            joint: name.to_string(),
            robot: self.name.clone(),
            known: self.movable_joint_names().join(", "),
        })
    }

    /// The links on fixed joints, which the simulator lumps into their parents as Gazebo
    /// does (their frames stay for FK, tf and the tip), with the link each joins.
    pub fn lumped_links(&self) -> Vec<(&str, &str)> {
        self.joints
            .iter()
            .filter(|j| j.kind == JointKind::Fixed)
            .map(|j| (self.links[j.child].name.as_str(), self.links[j.parent].name.as_str()))
            .collect()
    }

    /// Movable, non-mimic joints in tree order (depth first from the root): the joint
    /// order of `joint_states` and of every joint vector braco exchanges.
    pub fn movable_joints(&self) -> Vec<JointId> {
        let mut out = Vec::new();
        let mut stack = vec![self.root];
        while let Some(link) = stack.pop() {
            for &j in self.links[link].child_joints.iter().rev() {
                stack.push(self.joints[j].child);
            }
            if let Some(j) = self.links[link].parent_joint {
                if self.joints[j].kind.is_movable() && self.joints[j].mimic.is_none() {
                    out.push(j);
                }
            }
        }
        out
    }

    /// The joint that joint `j` follows in the end, with the relation: `q_j = multiplier ·
    /// q_leader + offset` as `(leader, multiplier, offset)`; `(j, 1, 0)` for a joint that
    /// mimics nothing. Mimics of mimics are resolved (a loaded robot has no mimic cycle).
    pub fn mimic_leader(&self, j: JointId) -> (JointId, f64, f64) {
        crate::validate::leader_of(self, &self.joints[j].name).unwrap_or((j, 1.0, 0.0))
    }

    /// Joints that mimic another, in file order.
    pub fn mimic_joints(&self) -> Vec<JointId> {
        (0..self.joints.len()).filter(|&j| self.joints[j].mimic.is_some() && self.joints[j].kind.is_movable()).collect()
    }

    /// Names of [`Robot::movable_joints`].
    pub fn movable_joint_names(&self) -> Vec<String> {
        self.movable_joints().into_iter().map(|j| self.joints[j].name.clone()).collect()
    }

    /// Each movable joint's `<ros2_control>` `initial_value` (0 where none is given), in
    /// [`Robot::movable_joints`] order; empty when the description gives none. The
    /// simulator starts there unless a launch says otherwise.
    pub fn initial_positions(&self) -> Vec<f64> {
        let given = |name: &str| self.ros2_control.iter().flat_map(|b| &b.joints).find(|j| j.name == name).and_then(|j| j.initial_position);
        let names = self.movable_joint_names();
        if names.iter().all(|n| given(n).is_none()) {
            return Vec::new();
        }
        names.iter().map(|n| given(n).unwrap_or(0.0)).collect()
    }

    /// The joints from the root to `link`, root first.
    pub fn path_to(&self, link: LinkId) -> Vec<JointId> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(j) = self.links[at].parent_joint {
            path.push(j);
            at = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// The default end effector: the end of the arm, not a finger.
    ///
    /// From the root, go down while exactly one child branch holds movable joints (mimic
    /// ones counted); stop at the link where they branch (a hand, whose fingers are two
    /// branches) or end. From there take the deepest link reached through fixed joints only
    /// (a tool frame such as `tool0` or `hand_tcp` is preferred), the last in file order
    /// among the deepest.
    pub fn end_effector(&self) -> LinkId {
        let end = self.arm_end();
        // The deepest link under the arm's end through fixed joints only.
        let mut best = (0, end);
        let mut stack = vec![(end, 0usize)];
        while let Some((link, depth)) = stack.pop() {
            if (depth, link) > best {
                best = (depth, link);
            }
            for &j in &self.links[link].child_joints {
                if self.joints[j].kind == JointKind::Fixed {
                    stack.push((self.joints[j].child, depth + 1));
                }
            }
        }
        best.1
    }

    /// The link where the movable joints stop being one serial chain: the last link of the
    /// arm before a branch (a hand's fingers), or before the tree holds no more movable joints.
    pub fn arm_end(&self) -> LinkId {
        let mut at = self.root;
        loop {
            let moving: Vec<JointId> = self.links[at].child_joints.iter().copied().filter(|&j| self.moves_below(j)).collect();
            match moving.as_slice() {
                [j] => at = self.joints[*j].child,
                _ => return at,
            }
        }
    }

    /// Whether joint `j` or any joint below it moves.
    fn moves_below(&self, j: JointId) -> bool {
        let joint = &self.joints[j];
        joint.kind.is_movable() || self.links[joint.child].child_joints.iter().any(|&c| self.moves_below(c))
    }

    /// Links that can end a kinematic chain: the default [`Robot::end_effector`] first, then
    /// every other leaf link, each with the number of movable (non-mimic) joints from the root.
    pub fn tip_candidates(&self) -> Vec<(LinkId, usize)> {
        let dof =
            |l: LinkId| self.path_to(l).iter().filter(|&&j| self.joints[j].kind.is_movable() && self.joints[j].mimic.is_none()).count();
        let tip = self.end_effector();
        let mut out = vec![(tip, dof(tip))];
        out.extend((0..self.links.len()).filter(|&l| l != tip && self.links[l].child_joints.is_empty()).map(|l| (l, dof(l))));
        out
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        // + 0.0: an empty sum of f64 is -0.0, which prints as "-0.000 kg".
        self.links.iter().filter_map(|l| l.inertial.as_ref()).map(|i| i.mass).sum::<f64>() + 0.0
    }
}
