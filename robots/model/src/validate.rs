//! The checks every robot passes on load.

use nalgebra::SymmetricEigen;

use crate::{JointKind, Problem, Robot};

type LineOf<'a> = &'a dyn Fn(&str, &str) -> Option<usize>;

/// Links the joints into a tree and checks its shape: unique names, one root, each link at
/// most one parent, no loops.
pub(crate) fn link_tree(robot: &mut Robot, line_of: LineOf) -> Vec<Problem> {
    let mut problems = Vec::new();
    let links = robot.links.iter().map(|l| l.name.as_str());
    let joints = robot.joints.iter().map(|j| j.name.as_str());
    for (tag, names) in [("link", links.collect::<Vec<_>>()), ("joint", joints.collect::<Vec<_>>())] {
        let mut seen = std::collections::HashSet::new();
        for name in names {
            if !seen.insert(name) {
                problems.push(Problem {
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
                element: format!("<joint name=\"{}\">", j.name),
                line: line_of("joint", &j.name),
                what: format!("link `{}` is already the child of joint `{}`: a link has one parent (URDF is a tree)", child.name, robot.joints[other].name),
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
            element: format!("<robot name=\"{}\">", robot.name),
            line: None,
            what: "every link is some joint's child: the joints form a loop".into(),
            fix: "remove the joint that closes the loop".into(),
        }),
        many => problems.push(Problem {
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

/// Physical checks: masses, inertias, limits, mimics.
pub(crate) fn physics(robot: &Robot, line_of: LineOf) -> Vec<Problem> {
    let mut problems = Vec::new();
    for l in &robot.links {
        let Some(inertial) = &l.inertial else { continue };
        let element = format!("<link name=\"{}\">", l.name);
        let mut bad = |what: String, fix: &str| problems.push(Problem { element: element.clone(), line: line_of("link", &l.name), what, fix: fix.into() });
        if !(inertial.mass > 0.0 && inertial.mass.is_finite()) {
            bad(format!("its mass is {} kg", inertial.mass), "give <mass value=\"...\"> a positive value in kg (or remove <inertial> for a massless frame)");
            continue;
        }
        let i = inertial.inertia;
        let eig = SymmetricEigen::new(i).eigenvalues;
        if eig.iter().any(|&e| !(e > 0.0) || !e.is_finite()) {
            bad(
                format!("its inertia is not positive definite (principal moments {:.4}, {:.4}, {:.4} kg·m²)", eig[0], eig[1], eig[2]),
                "check ixx, iyy, izz (> 0) and the products ixy, ixz, iyz; `braco robot inertia MESH.stl` computes them from a mesh",
            );
            continue;
        }
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let tol = 1e-9 * (a + b + c);
        if a + b < c - tol || b + c < a - tol || a + c < b - tol {
            bad(
                format!("its principal moments {a:.4}, {b:.4}, {c:.4} kg·m² break the triangle inequality (no real body has them)"),
                "each principal moment must be at most the sum of the other two; recompute the inertia",
            );
        }
    }
    for j in &robot.joints {
        let element = format!("<joint name=\"{}\">", j.name);
        let mut bad = |what: String, fix: &str| problems.push(Problem { element: element.clone(), line: line_of("joint", &j.name), what, fix: fix.into() });
        if matches!(j.kind, JointKind::Revolute | JointKind::Prismatic) && j.limits.lower > j.limits.upper {
            bad(format!("lower limit {} > upper limit {}", j.limits.lower, j.limits.upper), "swap them in <limit lower=\"...\" upper=\"...\">");
        }
        if j.kind.is_movable() && (j.limits.effort < 0.0 || j.limits.velocity < 0.0) {
            bad(format!("effort {} or velocity {} limit is negative", j.limits.effort, j.limits.velocity), "limits are magnitudes: make them positive");
        }
        if let Some(m) = &j.mimic {
            if !robot.joints.iter().any(|o| o.name == m.joint && o.kind.is_movable()) {
                bad(format!("it mimics `{}`, which is not a movable joint of this robot", m.joint), "fix <mimic joint=\"...\">");
            }
        }
        if j.damping < 0.0 || j.friction < 0.0 {
            bad(format!("damping {} or friction {} is negative", j.damping, j.friction), "make <dynamics damping friction> non-negative");
        }
    }
    problems
}
