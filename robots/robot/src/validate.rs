//! The checks every robot passes on load.

use nalgebra::SymmetricEigen;

use crate::{JointKind, Problem, Robot, Stops};

type LineOf<'a> = &'a dyn Fn(&str, &str) -> Option<usize>;

/// Links the joints into a tree and checks its shape: unique names, one root, each link at
/// most one parent, no loops.
pub(crate) fn link_tree(robot: &mut Robot, line_of: LineOf<'_>) -> Vec<Problem> {
    let mut problems = Vec::new();
    let links = robot.links.iter().map(|l| l.name.as_str());
    let joints = robot.joints.iter().map(|j| j.name.as_str());
    for (tag, names) in [("link", links.collect::<Vec<_>>()), ("joint", joints.collect::<Vec<_>>())] {
        let mut seen = std::collections::HashSet::new();
        for name in names {
            if !seen.insert(name) {
                problems.push(Problem {
                    stops: Stops::Loading,
                    element: format!("<{tag} name=\"{name}\">"),
                    line: line_of(tag, name),
                    what: format!("this {tag} name is used twice"),
                    fix: format!("give every {tag} its own name"),
                });
            }
        }
    }
    for (id, j) in robot.joints.iter().enumerate() {
        let child = &mut robot.links[j.child];
        if let Some(other) = child.parent_joint {
            problems.push(Problem {
                stops: Stops::Loading,
                element: format!("<joint name=\"{}\">", j.name),
                line: line_of("joint", &j.name),
                what: format!(
                    "link `{}` is already the child of joint `{}`: a link has one parent (URDF is a tree)",
                    child.name, robot.joints[other].name
                ),
                fix: "remove one of the two joints (closed chains are not URDF)".into(),
            });
        } else {
            child.parent_joint = Some(id);
        }
    }
    for (id, j) in robot.joints.iter().enumerate() {
        if robot.links[j.child].parent_joint == Some(id) {
            robot.links[j.parent].child_joints.push(id);
        }
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| robot.links[l].parent_joint.is_none()).collect();
    match roots.as_slice() {
        [root] => robot.root = *root,
        [] => problems.push(Problem {
            stops: Stops::Loading,
            element: format!("<robot name=\"{}\">", robot.name),
            line: None,
            what: "every link is some joint's child: the joints form a loop".into(),
            fix: "remove the joint that closes the loop".into(),
        }),
        many => problems.push(Problem {
            stops: Stops::Loading,
            element: format!("<robot name=\"{}\">", robot.name),
            line: None,
            what: format!(
                "{} links have no parent ({}): a robot has one root",
                many.len(),
                many.iter().map(|&l| robot.links[l].name.as_str()).collect::<Vec<_>>().join(", ")
            ),
            fix: "join each of them to the tree with a <joint>, or remove the unused links".into(),
        }),
    }
    // A loop not through the root: a link that cannot reach the root.
    if roots.len() == 1 {
        for l in 0..robot.links.len() {
            let mut at = l;
            let mut steps = 0;
            while let Some(j) = robot.links[at].parent_joint {
                at = robot.joints[j].parent;
                steps += 1;
                if steps > robot.joints.len() {
                    problems.push(Problem {
                        stops: Stops::Loading,
                        element: format!("<link name=\"{}\">", robot.links[l].name),
                        line: line_of("link", &robot.links[l].name),
                        what: "this link is on a loop of joints".into(),
                        fix: "remove the joint that closes the loop".into(),
                    });
                    break;
                }
            }
        }
    }
    problems
}

/// Physical checks: masses, inertias, limits, mimics. What kinematics needs (limits,
/// mimics) stops loading; masses and inertias stop only the simulator, or nothing where
/// braco can go on as Gazebo and MuJoCo do.
pub(crate) fn physics(robot: &Robot, line_of: LineOf<'_>) -> Vec<Problem> {
    let mut problems = Vec::new();
    for l in &robot.links {
        let Some(inertial) = &l.inertial else { continue };
        // A link on a fixed joint is lumped into its parent for the simulator, as Gazebo does
        // (mass, centre of mass and inertia combined): a dummy frame's degenerate inertia
        // (a tool frame of 1e-9 kg and no inertia) is then no error; the body it joins is checked.
        let lumped = l.parent_joint.is_some_and(|j| robot.joints[j].kind == JointKind::Fixed);
        let element = format!("<link name=\"{}\">", l.name);
        let mut bad = |stops: Stops, what: String, fix: &str| {
            problems.push(Problem { stops, element: element.clone(), line: line_of("link", &l.name), what, fix: fix.into() })
        };
        if lumped && inertial.mass.is_finite() && inertial.mass >= 0.0 && inertial.inertia.iter().all(|v| v.is_finite()) {
            continue;
        }
        if !(inertial.mass > 0.0 && inertial.mass.is_finite()) {
            bad(
                Stops::Simulation,
                format!("its mass is {} kg", inertial.mass),
                "give <mass value=\"...\"> a positive value in kg (or 0, or no <inertial>, for a massless frame)",
            );
            continue;
        }
        let eig = SymmetricEigen::new(inertial.inertia).eigenvalues;
        if eig.iter().any(|&e| e <= 0.0 || !e.is_finite()) {
            bad(
                Stops::Simulation,
                format!("its inertia is not positive definite (principal moments {:.4}, {:.4}, {:.4} kg·m²)", eig[0], eig[1], eig[2]),
                "check ixx, iyy, izz (> 0) and the products ixy, ixz, iyz; `braco robot inertia MESH` computes them from a mesh",
            );
            continue;
        }
        if let Some(excess) = inertial.triangle_excess() {
            let mean = inertial.inertia.trace() / 3.0;
            bad(
                Stops::Nothing,
                format!(
                    "its principal moments {}, {}, {} kg·m² break the triangle inequality by {:.1} % (no rigid body has them; identified inertias often do)",
                    moment(eig[0]),
                    moment(eig[1]),
                    moment(eig[2]),
                    excess * 100.0
                ),
                &format!("the simulator balances them as MuJoCo's balanceinertia does: all three {} kg·m² (their mean); recompute the inertia to keep your own", moment(mean)),
            );
        }
    }
    for j in &robot.joints {
        let element = format!("<joint name=\"{}\">", j.name);
        let mut bad = |stops: Stops, what: String, fix: &str| {
            problems.push(Problem { stops, element: element.clone(), line: line_of("joint", &j.name), what, fix: fix.into() })
        };
        if matches!(j.kind, JointKind::Revolute | JointKind::Prismatic) && j.limits.lower > j.limits.upper {
            bad(
                Stops::Loading,
                format!("lower limit {} > upper limit {}", j.limits.lower, j.limits.upper),
                "swap them in <limit lower=\"...\" upper=\"...\">",
            );
        }
        if j.kind.is_movable() && (j.limits.effort < 0.0 || j.limits.velocity < 0.0) {
            bad(
                Stops::Simulation,
                format!("effort {} or velocity {} limit is negative", j.limits.effort, j.limits.velocity),
                "limits are magnitudes: make them positive",
            );
        }
        if let Some(m) = &j.mimic {
            match robot.joints.iter().find(|o| o.name == m.joint) {
                None => {
                    bad(Stops::Loading, format!("it mimics `{}`, which is not a joint of this robot", m.joint), "fix <mimic joint=\"...\">")
                }
                Some(o) if !o.kind.is_movable() => bad(
                    Stops::Loading,
                    format!("it mimics `{}`, which is {}, not movable", m.joint, o.kind.as_str()),
                    "mimic a revolute, continuous or prismatic joint",
                ),
                Some(_) if leader_of(robot, &j.name).is_none() => bad(
                    Stops::Loading,
                    format!("its <mimic> chain comes back to itself (`{}` → `{}` → …)", j.name, m.joint),
                    "make one joint of the cycle a leader: remove its <mimic>",
                ),
                Some(_) => {}
            }
            if !(m.multiplier.is_finite() && m.offset.is_finite()) {
                bad(
                    Stops::Loading,
                    format!("its mimic multiplier {} or offset {} is not a number", m.multiplier, m.offset),
                    "give <mimic multiplier offset> finite values",
                );
            }
        }
        if j.damping < 0.0 || j.friction < 0.0 {
            bad(
                Stops::Simulation,
                format!("damping {} or friction {} is negative", j.damping, j.friction),
                "make <dynamics damping friction> non-negative",
            );
        }
    }
    problems
}

/// A moment of inertia for a message: four decimals where that shows it, else scientific.
fn moment(v: f64) -> String {
    if (1e-2..1e4).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}

/// The joint a mimic joint follows in the end (mimics of mimics resolved): `q = multiplier ·
/// q_leader + offset`. None for a cycle or a missing joint; the joint itself when it mimics
/// nothing.
pub(crate) fn leader_of(robot: &Robot, joint: &str) -> Option<(usize, f64, f64)> {
    let mut at = robot.joint_id(joint)?;
    let (mut multiplier, mut offset) = (1.0, 0.0);
    for _ in 0..=robot.joints.len() {
        match &robot.joints[at].mimic {
            None => return Some((at, multiplier, offset)),
            Some(m) => {
                // q_at = m.mult · q_next + m.off, and q_joint = multiplier · q_at + offset.
                offset += multiplier * m.offset;
                multiplier *= m.multiplier;
                at = robot.joint_id(&m.joint)?;
            }
        }
    }
    None
}

/// `<ros2_control>` joints that the robot does not have, and interfaces braco does not drive.
pub(crate) fn ros2_control(robot: &Robot, lines: bool) -> Vec<Problem> {
    let mut problems = Vec::new();
    for block in &robot.ros2_control {
        for j in &block.joints {
            let line = lines.then_some(j.line);
            let element = format!("<ros2_control name=\"{}\"><joint name=\"{}\">", block.name, j.name);
            match robot.joint_id(&j.name) {
                None => problems.push(Problem {
                    stops: Stops::Nothing,
                    element,
                    line,
                    what: format!("robot `{}` has no joint `{}`", robot.name, j.name),
                    fix: format!(
                        "fix the name (the movable joints are {}); braco ignores this entry until then",
                        robot.movable_joint_names().join(", ")
                    ),
                }),
                Some(id) if !robot.joints[id].kind.is_movable() => problems.push(Problem {
                    stops: Stops::Nothing,
                    element,
                    line,
                    what: format!("joint `{}` is {}: it has no interfaces", j.name, robot.joints[id].kind.as_str()),
                    fix: "remove the entry; braco ignores it".into(),
                }),
                Some(_) => {
                    for i in j.command_interfaces.iter().filter(|i| !["position", "velocity", "effort"].contains(&i.as_str())) {
                        problems.push(Problem {
                            stops: Stops::Nothing,
                            element: element.clone(),
                            line,
                            what: format!("command interface `{i}` is not one braco's simulator has"),
                            fix: "use position, velocity or effort; braco ignores this interface".into(),
                        });
                    }
                }
            }
        }
    }
    problems
}
