use std::collections::HashMap;

use braco_robot::{Geometry, JointKind, Robot};
use nalgebra::{Isometry3, Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

/// Standard gravity, m/s² (CGPM 1901; the value ISO 80000-3 gives for g_n).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Simulation settings. The defaults override rapier's where they do not fit an arm.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// s, physics step (rapier's default is 1/60; an arm under PID wants 1 kHz).
    pub dt: f64,
    /// m/s², world frame.
    pub gravity: [f64; 3],
    /// Constraint solver iterations (rapier's default 4; 1 is enough for joint limits alone).
    pub solver_iterations: usize,
    /// Whether to add a ground plane at z = 0 that the links' collision shapes hit.
    pub ground: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig { dt: 1e-3, gravity: [0.0, 0.0, -STANDARD_GRAVITY], solver_iterations: 4, ground: true }
    }
}

/// A robot the simulator cannot build, or input it refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A moving link (with everything below it) has no mass: its acceleration is undefined.
    #[error("link `{link}` moves (joint `{joint}`) but it and the links below it have no mass: give it an <inertial>")]
    MasslessLink {
        /// The link.
        link: String,
        /// The joint that moves it.
        joint: String,
    },
    /// A joint type the simulator does not handle.
    #[error("joint `{joint}` is {kind}: the simulator takes revolute, continuous, prismatic and fixed joints")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
    },
    /// Efforts (or positions) for a joint the robot does not have.
    #[error("no joint `{joint}` in robot `{robot}`; its joints are: {known}")]
    UnknownJoint {
        /// The name given.
        joint: String,
        /// The robot.
        robot: String,
        /// Its movable joints.
        known: String,
    },
    /// Names and values of different lengths.
    #[error("{names} joint names but {values} values")]
    LengthMismatch {
        /// Names given.
        names: usize,
        /// Values given.
        values: usize,
    },
    /// A NaN or infinite value.
    #[error("joint `{joint}`: {value} is not a finite number")]
    NotFinite {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
    },
    /// The description has problems that stop the simulator (listed, with their fixes).
    #[error("{0}")]
    Robot(String),
    /// rapier refused the model (should not happen for a valid tree).
    #[error("rapier could not build joint `{0}`")]
    Build(String),
}

struct SimJoint {
    name: String,
    prismatic: bool,
    handle: MultibodyJointHandle,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// Joint axis in the child link frame.
    axis: Vector3<f64>,
    lower: f64,
    upper: f64,
    effort_limit: f64,
    velocity_limit: f64,
    damping: f64,
    friction: f64,
}

/// A mimic joint, held to its leader by a joint motor.
struct SimMimic {
    handle: MultibodyJointHandle,
    prismatic: bool,
    /// Index of the leader in `Sim::joints`.
    leader: usize,
    multiplier: f64,
    offset: f64,
    /// N·m/rad or N/m.
    stiffness: f64,
    /// N·m or N.
    max_force: f64,
}

/// A simulated robot: rapier's world, the joints' efforts, and the clock.
pub struct Sim {
    robot_name: String,
    config: SimConfig,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    joints: Vec<SimJoint>,
    mimics: Vec<SimMimic>,
    /// Every link: its name, the body it is part of, and its pose in that body's frame.
    links: Vec<(String, RigidBodyHandle, Isometry3<f64>)>,
    index: HashMap<String, usize>,
    command: Vec<f64>,
    /// Position targets of the joints driven through their position interface.
    position_target: Vec<Option<f64>>,
    applied: Vec<f64>,
    /// The multibodies the joints belong to (one for a tree on a fixed root).
    multibodies: Vec<MultibodyIndex>,
    time: f64,
    steps: u64,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim").finish_non_exhaustive()
    }
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    (*iso).into()
}

fn iso(p: &Pose) -> Isometry3<f64> {
    (*p).into()
}

fn vec(v: Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A rotation taking the x axis onto `axis`: rapier's free joint axis is the frame's x.
fn x_to(axis: &Unit<Vector3<f64>>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI))
}

impl Sim {
    /// Builds the simulation of `robot`, all joints at zero.
    pub fn new(robot: &Robot, config: SimConfig) -> Result<Sim, SimError> {
        Sim::with_positions(robot, config, &[])
    }

    /// Builds the simulation with initial joint positions (`robot.movable_joints()` order;
    /// missing trailing values are zero).
    pub fn with_positions(robot: &Robot, config: SimConfig, q0: &[f64]) -> Result<Sim, SimError> {
        robot.fit_for_simulation().map_err(|e| SimError::Robot(e.to_string()))?;
        let mut params = IntegrationParameters { dt: config.dt, ..IntegrationParameters::default() };
        params.num_solver_iterations = config.solver_iterations.max(1);
        // No continuous collision detection: at 1 kHz an arm's link moves millimetres per
        // step, far less than its own size, so nothing tunnels through the ground; the
        // check alone costs about 1 % of a step.
        params.max_ccd_substeps = 0;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibody_joints = MultibodyJointSet::new();

        // Subtree masses, to refuse a massless moving link before rapier sees it.
        let mut subtree = vec![0.0; robot.links.len()];
        fn mass_below(robot: &Robot, link: usize, out: &mut [f64]) -> f64 {
            let own = robot.links[link].inertial.as_ref().map_or(0.0, |i| i.mass);
            let m = own + robot.links[link].child_joints.iter().map(|&j| mass_below(robot, robot.joints[j].child, out)).sum::<f64>();
            out[link] = m;
            m
        }
        mass_below(robot, robot.root, &mut subtree);

        let poses = link_poses_at(robot, q0);
        // Fixed joints are folded away, as Gazebo's URDF import does ("fixed joint
        // lumping"): a link fixed to its parent becomes part of the parent's body, with
        // its mass, inertia and shapes. The multibody then has one link per moving body,
        // and its dynamics (dense, in rapier) cost less. Poses of folded links are their
        // body's pose times their fixed offset.
        let (owner, offset) = fold_fixed_joints(robot);
        let mut handles = vec![RigidBodyHandle::invalid(); robot.links.len()];
        let arm = InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
        for i in (0..robot.links.len()).filter(|&i| owner[i] == i) {
            let builder = if i == robot.root { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
            let mut builder = builder.pose(pose(&poses[i])).can_sleep(false).linear_damping(0.0).angular_damping(0.0);
            // Identified inertias that break the triangle inequality are balanced (the
            // loader's warning says so); the rest go in as published.
            let balanced: Vec<(Isometry3<f64>, braco_robot::Inertial)> = (0..robot.links.len())
                .filter(|&l| owner[l] == i)
                .filter_map(|l| {
                    robot.links[l].inertial.as_ref().map(|a| (offset[l], braco_robot::Inertial { inertia: a.balanced(), ..a.clone() }))
                })
                .collect();
            let parts: Vec<(Isometry3<f64>, &braco_robot::Inertial)> = balanced.iter().map(|(o, a)| (*o, a)).collect();
            if let Some((com, mass, inertia)) = lumped_inertia(&parts) {
                // nalgebra stores column-major, as glam's from_cols_slice reads.
                let mat = rapier3d_f64::math::Matrix::from_cols_slice(inertia.as_slice());
                builder = builder.additional_mass_properties(MassProperties::with_inertia_matrix(vec(com), mass, mat));
            }
            handles[i] = bodies.insert(builder.build());
        }
        for i in 0..robot.links.len() {
            handles[i] = handles[owner[i]];
            // Links collide only with the ground (a multibody's self-contacts are off), so
            // without a ground their shapes would cost time and do nothing.
            for shape in robot.links[i].collisions.iter().filter(|_| config.ground) {
                let Some(c) = collider(&shape.geometry) else { continue };
                let c = c.position(pose(&(offset[i] * shape.origin))).density(0.0).collision_groups(arm).friction(0.8).build();
                colliders.insert_with_parent(c, handles[i], &mut bodies);
            }
        }
        if config.ground {
            let ground = bodies.insert(RigidBodyBuilder::fixed().build());
            let g = ColliderBuilder::halfspace(rapier3d_f64::na::Unit::new_unchecked(Vector::Z))
                .collision_groups(InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And))
                .friction(0.8)
                .build();
            colliders.insert_with_parent(g, ground, &mut bodies);
        }

        let mut joints = Vec::new();
        let mut mimic_handles = Vec::new();
        let movable = robot.movable_joints();
        for (j, joint) in robot.joints.iter().enumerate() {
            let frame = x_to(&joint.axis);
            let (free, prismatic) = match joint.kind {
                JointKind::Fixed => continue, // folded into the parent's body above
                JointKind::Revolute | JointKind::Continuous => (Some(JointAxis::AngX), false),
                JointKind::Prismatic => (Some(JointAxis::LinX), true),
                other => return Err(SimError::UnsupportedJoint { joint: joint.name.clone(), kind: other.as_str() }),
            };
            if free.is_some() && subtree[joint.child] <= 0.0 {
                return Err(SimError::MasslessLink { link: robot.links[joint.child].name.clone(), joint: joint.name.clone() });
            }
            let locked = match free {
                None => JointAxesMask::LOCKED_FIXED_AXES,
                Some(JointAxis::AngX) => JointAxesMask::LOCKED_REVOLUTE_AXES,
                Some(_) => JointAxesMask::LOCKED_PRISMATIC_AXES,
            };
            let mut b = GenericJointBuilder::new(locked)
                .local_frame1(pose(&(offset[joint.parent] * joint.origin * Isometry3::from_parts(Default::default(), frame))))
                .local_frame2(pose(&Isometry3::from_parts(Default::default(), frame)))
                .contacts_enabled(false);
            if let (Some(axis), JointKind::Revolute | JointKind::Prismatic) = (free, joint.kind) {
                b = b.limits(axis, [joint.limits.lower, joint.limits.upper]);
            }
            let handle = multibody_joints
                .insert(handles[joint.parent], handles[joint.child], b.build(), true)
                .ok_or_else(|| SimError::Build(joint.name.clone()))?;
            if free.is_some() && joint.mimic.is_some() {
                mimic_handles.push((j, handle, prismatic));
            }
            if free.is_some() && joint.mimic.is_none() && movable.contains(&j) {
                joints.push((
                    movable.iter().position(|&m| m == j).unwrap_or(0),
                    SimJoint {
                        name: joint.name.clone(),
                        prismatic,
                        handle,
                        parent: handles[joint.parent],
                        child: handles[joint.child],
                        axis: joint.axis.into_inner(),
                        lower: joint.limits.lower,
                        upper: joint.limits.upper,
                        effort_limit: if joint.limits.effort > 0.0 { joint.limits.effort } else { f64::INFINITY },
                        velocity_limit: if joint.limits.velocity > 0.0 { joint.limits.velocity } else { f64::INFINITY },
                        damping: joint.damping,
                        friction: joint.friction,
                    },
                ));
            }
        }
        joints.sort_by_key(|(i, _)| *i);
        let joints: Vec<SimJoint> = joints.into_iter().map(|(_, j)| j).collect();
        // Mimic joints (a gripper's second finger) are joints of their own in the multibody,
        // held to `multiplier · leader + offset` by a force-based motor: full URDF effort at
        // 1 mrad (1 mm) of error, as the position interface's drive servo.
        let mimics = mimic_handles
            .into_iter()
            .filter_map(|(j, handle, prismatic)| {
                let (leader, multiplier, offset) = robot.mimic_leader(j);
                let leader = joints.iter().position(|s| s.name == robot.joints[leader].name)?;
                let effort = robot.joints[j].limits.effort;
                let max_force = if effort > 0.0 { effort } else { joints[leader].effort_limit.min(1e6) };
                Some(SimMimic { handle, prismatic, leader, multiplier, offset, stiffness: (max_force / 1e-3).clamp(1e2, 1e7), max_force })
            })
            .collect();

        // Put the generalized coordinates at q0 (the bodies were placed there already).
        let mut sim = Sim {
            robot_name: robot.name.clone(),
            config,
            params,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            index: joints.iter().enumerate().map(|(i, j)| (j.name.clone(), i)).collect(),
            command: vec![0.0; joints.len()],
            position_target: vec![None; joints.len()],
            applied: vec![0.0; joints.len()],
            joints,
            mimics,
            links: robot.links.iter().zip(&handles).zip(&offset).map(|((l, h), o)| (l.name.clone(), *h, *o)).collect(),
            multibodies: Vec::new(),
            time: 0.0,
            steps: 0,
        };
        sim.displace_to(q0);
        let mut mbs: Vec<MultibodyIndex> = Vec::new();
        for j in &sim.joints {
            if let Some(l) = sim.multibody_joints.rigid_body_link(j.child) {
                if !mbs.contains(&l.multibody) {
                    mbs.push(l.multibody);
                }
            }
        }
        sim.multibodies = mbs;
        Ok(sim)
    }

    fn displace_to(&mut self, q0: &[f64]) {
        let q = |k: usize| q0.get(k).copied().unwrap_or(0.0);
        let mut targets: Vec<(MultibodyJointHandle, bool, f64)> =
            self.joints.iter().enumerate().map(|(k, j)| (j.handle, j.prismatic, q(k))).collect();
        targets.extend(self.mimics.iter().map(|m| (m.handle, m.prismatic, m.multiplier * q(m.leader) + m.offset)));
        for (handle, prismatic, target) in targets {
            if let Some((mb, link_id)) = self.multibody_joints.get_mut(handle) {
                let Some(link) = mb.link(link_id) else { continue };
                let dof = link.assembly_id();
                let current = link.joint().coords()[if prismatic { 0 } else { 3 }];
                let mut disp = vec![0.0; mb.ndofs()];
                if dof < disp.len() {
                    disp[dof] = target - current;
                    mb.apply_displacements(&disp);
                }
            }
        }
        let roots: Vec<_> =
            self.joints.iter().filter_map(|j| self.multibody_joints.get(j.handle).map(|(mb, _)| mb.root().rigid_body_handle())).collect();
        for root in roots {
            if let Some(link) = self.multibody_joints.rigid_body_link(root).copied() {
                if let Some(mb) = self.multibody_joints.get_multibody_mut(link.multibody) {
                    mb.forward_kinematics(&self.bodies, true);
                    mb.update_rigid_bodies(&mut self.bodies, true);
                }
            }
        }
    }

    /// The robot's name.
    pub fn robot_name(&self) -> &str {
        &self.robot_name
    }

    /// The settings it runs with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// s, simulated time since the start.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Physics steps since the start.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The driven joints, in `joint_states` order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Each named joint's index, checking that the names are the robot's, the values finite,
    /// and that there is one value per name.
    fn joint_indices(&self, names: &[String], values: &[f64]) -> Result<Vec<usize>, SimError> {
        if names.len() != values.len() {
            return Err(SimError::LengthMismatch { names: names.len(), values: values.len() });
        }
        names
            .iter()
            .zip(values)
            .map(|(n, v)| {
                let i = *self.index.get(n).ok_or_else(|| SimError::UnknownJoint {
                    joint: n.clone(),
                    robot: self.robot_name.clone(),
                    known: self.joint_names().join(", "),
                })?;
                if !v.is_finite() {
                    return Err(SimError::NotFinite { joint: n.clone(), value: *v });
                }
                Ok(i)
            })
            .collect()
    }

    /// Sets the efforts to apply from the next step on (N·m or N), by joint name. Joints not
    /// named keep their effort. Nothing changes if any name or value is refused.
    pub fn set_efforts(&mut self, names: &[String], efforts: &[f64]) -> Result<(), SimError> {
        let idx = self.joint_indices(names, efforts)?;
        for (i, v) in idx.into_iter().zip(efforts) {
            self.command[i] = *v;
        }
        Ok(())
    }

    /// Drives the named joints through their position interface from the next step on: the
    /// joint's drive servo (rapier's force-based joint motor, solved with the joint) holds it
    /// at the position, with at most the URDF effort; its effort command is ignored until
    /// [`Sim::release_positions`]. Positions are clamped to the URDF limits. Nothing changes if
    /// any name or value is refused.
    pub fn set_positions(&mut self, names: &[String], positions: &[f64]) -> Result<(), SimError> {
        let idx = self.joint_indices(names, positions)?;
        for (i, v) in idx.into_iter().zip(positions) {
            let j = &self.joints[i];
            let target = if j.lower.is_finite() && j.upper.is_finite() { v.clamp(j.lower, j.upper) } else { *v };
            self.position_target[i] = Some(target);
            // Full effort at 1 mrad (or 1 mm) of error; critically damped or more.
            let stiffness = if j.effort_limit.is_finite() { (j.effort_limit / 1e-3).clamp(1e3, 1e7) } else { 1e6 };
            let (axis, max_force, handle) =
                (if j.prismatic { JointAxis::LinX } else { JointAxis::AngX }, j.effort_limit.min(1e12), j.handle);
            if let Some((mb, link)) = self.multibody_joints.get_mut(handle) {
                if let Some(l) = mb.link_mut(link) {
                    l.joint.data.set_motor_model(axis, MotorModel::ForceBased);
                    l.joint.data.set_motor_position(axis, target, stiffness, 0.02 * stiffness);
                    l.joint.data.set_motor_max_force(axis, max_force);
                }
            }
        }
        Ok(())
    }

    /// Returns every joint to its effort interface (the drive servos let go).
    pub fn release_positions(&mut self) {
        for (i, j) in self.joints.iter().enumerate() {
            if self.position_target[i].take().is_some() {
                let axis = if j.prismatic { JointAxis::LinX } else { JointAxis::AngX };
                if let Some((mb, link)) = self.multibody_joints.get_mut(j.handle) {
                    if let Some(l) = mb.link_mut(link) {
                        l.joint.data.set_motor(axis, 0.0, 0.0, 0.0, 0.0);
                        l.joint.data.set_motor_max_force(axis, 0.0);
                    }
                }
            }
        }
    }

    /// Sets every joint's effort, in `joint_states` order.
    pub fn set_all_efforts(&mut self, efforts: &[f64]) -> Result<(), SimError> {
        let names = self.joint_names();
        self.set_efforts(&names, efforts)
    }

    /// rad or m, in `joint_states` order.
    pub fn positions(&self) -> Vec<f64> {
        self.joints.iter().map(|j| self.coord(j)).collect()
    }

    /// rad/s or m/s.
    pub fn velocities(&self) -> Vec<f64> {
        self.joints.iter().map(|j| self.rate(j)).collect()
    }

    /// N·m or N, the efforts applied in the last step (after saturation, with damping and friction).
    pub fn applied_efforts(&self) -> &[f64] {
        &self.applied
    }

    fn coord(&self, j: &SimJoint) -> f64 {
        self.multibody_joints
            .get(j.handle)
            .and_then(|(mb, id)| mb.link(id).map(|l| l.joint().coords()[if j.prismatic { 0 } else { 3 }]))
            .unwrap_or(f64::NAN)
    }

    fn rate(&self, j: &SimJoint) -> f64 {
        // The difference of the child's and parent's velocities along the axis: exact, where
        // rapier's joint_velocity() carries a small residual under motors.
        let (Some(c), Some(p)) = (self.bodies.get(j.child), self.bodies.get(j.parent)) else { return f64::NAN };
        let axis = c.position().rotation * vec(j.axis);
        if j.prismatic {
            (c.linvel() - p.velocity_at_point(c.center_of_mass())).dot(axis)
        } else {
            (c.angvel() - p.angvel()).dot(axis)
        }
    }

    /// Every link's pose in the world frame, in URDF link order.
    pub fn link_poses(&self) -> Vec<(String, Isometry3<f64>)> {
        self.links.iter().map(|(n, h, o)| (n.clone(), self.bodies.get(*h).map(|b| iso(b.position()) * o).unwrap_or_default())).collect()
    }

    /// One physics step of `dt`: saturate and apply the efforts, step rapier, advance time.
    pub fn step(&mut self) {
        for k in 0..self.joints.len() {
            let (q, v) = (self.coord(&self.joints[k]), self.rate(&self.joints[k]));
            let j = &self.joints[k];
            if self.position_target[k].is_some() {
                // The drive servo (a joint motor) does the work; no effort command.
                self.applied[k] = 0.0;
                continue;
            }
            let mut tau = self.command[k].clamp(-j.effort_limit, j.effort_limit);
            // ros_control's soft-limit semantics: no push further past a limit, and none in
            // the direction of motion above the velocity limit.
            if (q >= j.upper && tau > 0.0) || (q <= j.lower && tau < 0.0) || (v.abs() >= j.velocity_limit && tau * v > 0.0) {
                tau = 0.0;
            }
            // URDF <dynamics>: viscous damping, and Coulomb friction smoothed over 1 mrad/s.
            tau -= j.damping * v + j.friction * (v / 1e-3).tanh();
            self.applied[k] = tau;
            let Some(child) = self.bodies.get(j.child) else { continue };
            let axis = child.position().rotation * vec(j.axis);
            let com = child.center_of_mass();
            let (prismatic, handles) = (j.prismatic, [(j.child, 1.0), (j.parent, -1.0)]);
            for (h, s) in handles {
                if let Some(b) = self.bodies.get_mut(h) {
                    if prismatic {
                        b.add_force_at_point(axis * (s * tau), com, true);
                    } else {
                        b.add_torque(axis * (s * tau), true);
                    }
                }
            }
        }
        for m in &self.mimics {
            let leader = &self.joints[m.leader];
            let (q, v) = (self.coord(leader), self.rate(leader));
            let axis = if m.prismatic { JointAxis::LinX } else { JointAxis::AngX };
            if let Some((mb, link)) = self.multibody_joints.get_mut(m.handle) {
                if let Some(l) = mb.link_mut(link) {
                    l.joint.data.set_motor_model(axis, MotorModel::ForceBased);
                    l.joint.data.set_motor(axis, m.multiplier * q + m.offset, m.multiplier * v, m.stiffness, 0.02 * m.stiffness);
                    l.joint.data.set_motor_max_force(axis, m.max_force);
                }
            }
        }
        // rapier gives every multibody DoF a default damping (0.1); URDF damping is applied
        // above instead. The DoF layout settles on the first step, so this runs every step.
        for &m in &self.multibodies {
            if let Some(mb) = self.multibody_joints.get_multibody_mut(m) {
                mb.damping_mut().fill(0.0);
            }
        }
        let g = self.config.gravity;
        self.pipeline.step(
            Vector::new(g[0], g[1], g[2]),
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        for j in &self.joints {
            for h in [j.child, j.parent] {
                if let Some(b) = self.bodies.get_mut(h) {
                    b.reset_torques(false);
                    b.reset_forces(false);
                }
            }
        }
        self.steps += 1;
        self.time = self.steps as f64 * self.config.dt;
    }
}

/// For every link, the link whose body it is part of once fixed joints are folded away
/// (itself, for the root and the child of every moving joint), and its pose in that link's
/// frame.
fn fold_fixed_joints(robot: &Robot) -> (Vec<usize>, Vec<Isometry3<f64>>) {
    let mut owner: Vec<usize> = (0..robot.links.len()).collect();
    let mut offset = vec![Isometry3::identity(); robot.links.len()];
    let mut stack = vec![robot.root];
    while let Some(link) = stack.pop() {
        for &j in &robot.links[link].child_joints {
            let joint = &robot.joints[j];
            if joint.kind == JointKind::Fixed {
                owner[joint.child] = owner[link];
                offset[joint.child] = offset[link] * joint.origin;
            }
            stack.push(joint.child);
        }
    }
    (owner, offset)
}

/// The mass (kg), centre of mass (m) and inertia about it (kg·m²) of links rigidly joined,
/// each given with its pose in the body's frame; all in the body's frame. The parallel axis
/// theorem moves each link's inertia to the common centre of mass. None: no mass at all.
fn lumped_inertia(parts: &[(Isometry3<f64>, &braco_robot::Inertial)]) -> Option<(Vector3<f64>, f64, Matrix3<f64>)> {
    let placed: Vec<(f64, Vector3<f64>, Matrix3<f64>)> = parts
        .iter()
        .map(|(at, inertial)| {
            let frame = at * inertial.origin;
            let r: Rotation3<f64> = frame.rotation.to_rotation_matrix();
            (inertial.mass, frame.translation.vector, r.matrix() * inertial.inertia * r.matrix().transpose())
        })
        .collect();
    match placed.as_slice() {
        [] => None,
        // One link (the common case): its own numbers, unchanged by the sums below.
        [(m, c, i)] => Some((*c, *m, *i)),
        _ => {
            let mass: f64 = placed.iter().map(|p| p.0).sum();
            if mass <= 0.0 {
                return None;
            }
            let com = placed.iter().map(|(m, c, _)| c * *m).sum::<Vector3<f64>>() / mass;
            let inertia = placed.iter().map(|(m, c, i)| {
                let d = c - com;
                i + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m
            });
            Some((com, mass, inertia.sum()))
        }
    }
}

/// Link poses for initial joint values (zero where none given): the same placement the
/// multibody will have.
fn link_poses_at(robot: &Robot, q0: &[f64]) -> Vec<Isometry3<f64>> {
    let n = robot.movable_joints().len();
    let q: Vec<f64> = (0..n).map(|k| q0.get(k).copied().filter(|v| v.is_finite()).unwrap_or(0.0)).collect();
    braco_kinematics::link_poses(robot, &q).unwrap_or_else(|_| vec![Isometry3::identity(); robot.links.len()])
}

fn collider(g: &Geometry) -> Option<ColliderBuilder> {
    Some(match g {
        Geometry::Box { size } => ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
        // rapier's cylinders stand along y; URDF's along z.
        Geometry::Cylinder { radius, length } => {
            ColliderBuilder::cylinder(length / 2.0, *radius).rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
        }
        Geometry::Sphere { radius } => ColliderBuilder::ball(*radius),
        Geometry::Mesh { mesh, .. } => {
            let pts: Vec<Vector> = mesh.vertices.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
            ColliderBuilder::convex_hull(&pts)?
        }
    })
}

#[cfg(test)]
mod tests {
    use nalgebra::{Isometry3, Matrix3, Vector3};

    use super::lumped_inertia;

    fn solid_box(mass: f64, [x, y, z]: [f64; 3]) -> braco_robot::Inertial {
        // A solid box's principal moments, m (b² + c²) / 12 (any mechanics text).
        let k = mass / 12.0;
        braco_robot::Inertial {
            origin: Isometry3::identity(),
            mass,
            inertia: Matrix3::from_diagonal(&Vector3::new(k * (y * y + z * z), k * (x * x + z * z), k * (x * x + y * y))),
        }
    }

    #[test]
    fn links_on_fixed_joints_combine_by_the_parallel_axis_theorem() {
        // A 2 kg box at the origin and a 1 kg box 0.3 m up z, turned 90° about z, and a
        // 1e-9 kg frame with no inertia 0.1 m further (the SO-101's tool frame).
        let a = solid_box(2.0, [0.1, 0.2, 0.3]);
        let b = solid_box(1.0, [0.05, 0.1, 0.2]);
        let frame = braco_robot::Inertial { origin: Isometry3::identity(), mass: 1e-9, inertia: Matrix3::zeros() };
        let turned = Isometry3::new(Vector3::new(0.0, 0.0, 0.3), Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        let tip = Isometry3::translation(0.0, 0.0, 0.4);
        let (com, mass, inertia) = lumped_inertia(&[(Isometry3::identity(), &a), (turned, &b), (tip, &frame)]).unwrap();
        // By hand: the masses add, the centre of mass is their weighted mean, each inertia is
        // turned into the body frame (b's x and y moments swap) and moved by m·(|d|² I − d dᵀ).
        let m = 3.0 + 1e-9;
        let z = (1.0 * 0.3 + 1e-9 * 0.4) / m;
        assert!((mass - m).abs() < 1e-12 && com.x.abs() < 1e-12 && com.y.abs() < 1e-12 && (com.z - z).abs() < 1e-12, "{mass} {com:?}");
        let (ia, ib) = (a.inertia, b.inertia);
        let shift = |mass: f64, dz: f64| mass * dz * dz;
        let ixx = ia[(0, 0)] + shift(2.0, z) + ib[(1, 1)] + shift(1.0, 0.3 - z) + shift(1e-9, 0.4 - z);
        let iyy = ia[(1, 1)] + shift(2.0, z) + ib[(0, 0)] + shift(1.0, 0.3 - z) + shift(1e-9, 0.4 - z);
        let izz = ia[(2, 2)] + ib[(2, 2)];
        let expected = Matrix3::from_diagonal(&Vector3::new(ixx, iyy, izz));
        assert!((inertia - expected).abs().max() < 1e-12, "{inertia} vs {expected}");
    }
}
