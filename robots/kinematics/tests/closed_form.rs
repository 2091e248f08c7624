//! The 6-DOF closed form on the UR5 (three parallel axes) and on a spherical-wrist arm
//! written here: every branch confirmed by FK, the set the numerical solver finds from many
//! seeds contained in it, angles wrapped nearest the current joints and the nearest motion
//! first, singular and unreachable targets named.

use std::f64::consts::TAU;

use braco_kinematics::{
    ik::{self, Solver, Target},
    ik6::{Closed6, Family},
    Chain,
};
use braco_robot::{Robot, SearchPath};
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};
use serial::Joint;

#[path = "support/opw.rs"]
mod opw;
#[path = "support/serial.rs"]
mod serial;

/// A PUMA-like arm: base yaw, shoulder and elbow pitch (with lateral and forward offsets),
/// then a roll–pitch–roll wrist whose axes meet 0.2 m past the elbow.
fn wrist_joints(lower: f64, upper: f64) -> Vec<Joint> {
    let (y, z) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let at = |xyz, axis| Joint::at(xyz, axis, (lower, upper));
    vec![
        at([0.0, 0.0, 0.5], z),
        at([0.0, 0.15, 0.2], y),
        at([0.0, -0.05, 0.45], y),
        at([0.05, 0.0, 0.2], z),
        at([0.0, 0.0, 0.2], y),
        at([0.0; 3], z),
    ]
}

/// The PUMA-like arm of `joints`, to its tool 0.1 m past the wrist.
fn wrist_chain(joints: &[Joint]) -> Chain {
    let text = serial::urdf("wrist6", joints, 2.0, Some([0.0, 0.0, 0.1]));
    let robot = Robot::from_urdf_str(&text, "wrist6.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap();
    Chain::new(&robot, Some("tool")).unwrap()
}

fn wrist_arm(lower: f64, upper: f64) -> Chain {
    wrist_chain(&wrist_joints(lower, upper))
}

fn ur5() -> Chain {
    Chain::new(&Robot::builtin("ur5").unwrap(), None).unwrap()
}

fn random_q(chain: &Chain, rng: &mut impl Rng) -> Vec<f64> {
    chain.joints().iter().map(|j| rng.random_range(j.lower.max(-3.1)..=j.upper.min(3.1))).collect()
}

/// Whether `a` and `b` are the same joint angles up to whole turns.
fn same_turns(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        let d = (x - y).rem_euclid(TAU);
        d.min(TAU - d) < tol
    })
}

#[test]
fn the_ur5_and_a_spherical_wrist_arm_are_read_as_their_families_and_other_arms_are_not() {
    assert_eq!(Closed6::new(&ur5()).unwrap().family(), Family::ThreeParallel);
    assert_eq!(Closed6::new(&wrist_arm(-6.0, 6.0)).unwrap().family(), Family::SphericalWrist);
    for name in ["arm_model", "panda"] {
        let e = Closed6::new(&Chain::new(&Robot::builtin(name).unwrap(), None).unwrap()).unwrap_err().to_string();
        assert!(e.contains("exactly 6 joints"), "{name}: {e}");
    }
    assert_eq!(Solver::for_chain(&ur5()).name(), "closed_form");
    assert_eq!(Solver::for_chain(&Chain::new(&Robot::builtin("panda").unwrap(), None).unwrap()).name(), "numerical");
}

#[test]
fn every_branch_of_random_poses_is_confirmed_by_fk_and_holds_the_pose_it_came_from() {
    for (name, chain) in [("ur5", ur5()), ("wrist6", wrist_arm(-6.0, 6.0))] {
        let mut solver = Solver::for_chain(&chain);
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut eight = 0;
        for _ in 0..300 {
            let q = random_q(&chain, &mut rng);
            let pose = chain.fk(&q).unwrap();
            let current = random_q(&chain, &mut rng);
            let found = solver.solve_all(&Target::pose(&pose), &current, &ik::NumericalOptions::default()).unwrap();
            assert!(found.iter().any(|s| same_turns(&s.q, &q, 1e-6)), "{name}: the pose of {q:?} was not solved back to it");
            for s in &found {
                let p = chain.fk(&s.q).unwrap();
                assert!((p.translation.vector - pose.translation.vector).norm() < 1e-9 && p.rotation.angle_to(&pose.rotation) < 1e-9);
                // No equivalent angle within the limits is nearer where the arm is.
                let nearest =
                    s.q.iter().zip(&current).zip(chain.joints()).all(|((a, c), j)| {
                        [a - TAU, a + TAU].iter().all(|b| *b < j.lower || *b > j.upper || (b - c).abs() >= (a - c).abs())
                    });
                assert!(nearest, "{name}: not wrapped near: {:?} from {current:?}", s.q);
            }
            eight += usize::from(found.len() == 8);
        }
        // Limits of ±6 rad hold every branch: eight wherever the pose is not near a boundary.
        assert!(eight > 200, "{name}: only {eight} of 300 random poses had 8 branches");
    }
}

#[test]
fn the_numerical_solver_from_many_seeds_finds_nothing_the_closed_form_missed() {
    for (name, chain) in [("ur5", ur5()), ("wrist6", wrist_arm(-6.0, 6.0))] {
        let closed = Closed6::new(&chain).unwrap();
        let mut numerical = ik::Numerical::new(&chain);
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        for _ in 0..30 {
            let q = random_q(&chain, &mut rng);
            let pose = chain.fk(&q).unwrap();
            let cands = closed.candidates(&pose, &q).unwrap();
            // Within 0.01 rad: near a stretched elbow the numerical answer (1e-5 m) lies a few
            // 1e-4 rad from the exact one; distinct branches are far more apart.
            for seed in 0..20 {
                let start = random_q(&chain, &mut rng);
                let opts = ik::NumericalOptions { max_restarts: 0, seed, ..Default::default() };
                if let Ok(s) = numerical.solve(&Target::pose(&pose), &start, &opts) {
                    assert!(
                        cands.iter().any(|c| same_turns(&c.q, &s.q, 1e-2)),
                        "{name}: the numerical solver found {:?}, which is none of the closed form's {} branches: {:?} (pose of {q:?})",
                        s.q,
                        cands.len(),
                        cands.iter().map(|c| c.q).collect::<Vec<_>>()
                    );
                }
            }
        }
    }
}

#[test]
fn on_the_ur5_a_position_goal_moves_no_joint_more_than_it_must() {
    // The case of the issue: move_to.py 0.4 0.2 0.3 from the UR5's rest; the former answer
    // swung the base 3.17 rad and two wrist joints nearly a full turn.
    let chain = ur5();
    let mut solver = Solver::for_chain(&chain);
    let current = vec![0.0; 6];
    let found = solver.solve_all(&Target::position(0.4, 0.2, 0.3), &current, &ik::NumericalOptions::default()).unwrap();
    let best = &found[0];
    let moves: Vec<f64> = best.q.iter().zip(&current).map(|(a, b)| (a - b).abs()).collect();
    assert!(moves.iter().all(|m| *m <= std::f64::consts::PI), "{moves:?}");
    for s in &found[1..] {
        assert!(ik::motion(&chain, &current, &best.q) <= ik::motion(&chain, &current, &s.q));
    }
    // Every answer, the numerical descent's among them, is wrapped nearest where the arm is.
    for s in &found {
        for ((a, c), j) in s.q.iter().zip(&current).zip(chain.joints()) {
            let nearer = [a - TAU, a + TAU].into_iter().find(|b| *b >= j.lower && *b <= j.upper && (b - c).abs() < (a - c).abs());
            assert!(nearer.is_none(), "{} ({:?}) is not wrapped near {current:?}: {a} has {nearer:?}", j.name, s.branch);
        }
    }
    let tip = chain.fk(&best.q).unwrap().translation.vector;
    assert!((tip - nalgebra::Vector3::new(0.4, 0.2, 0.3)).norm() < 1e-5);
    // The orientation stays what it was: a position goal does not turn the tool.
    let before = chain.fk(&current).unwrap().rotation;
    assert!(chain.fk(&best.q).unwrap().rotation.angle_to(&before) < 1e-6, "the tool turned");
}

#[test]
fn a_singular_wrist_is_solved_with_the_free_joint_kept_and_named() {
    for (name, chain, free) in [("ur5", ur5(), 5), ("wrist6", wrist_arm(-6.0, 6.0), 3)] {
        let mut solver = Solver::for_chain(&chain);
        // q5 = 0: axes 4 and 6 on one line, only q4 + q6 counts; the solver keeps the free
        // one (joint 6 of the UR family, joint 4 of a spherical wrist) where it is.
        let q = [0.3, -1.0, 1.2, -0.4, 0.0, 0.7];
        let pose = chain.fk(&q).unwrap();
        let current = [0.25, -1.0, 1.2, -0.1, 0.05, 0.2];
        let found = solver.solve_all(&Target::pose(&pose), &current, &ik::NumericalOptions::default()).unwrap();
        let aligned: Vec<_> = found.iter().filter(|s| s.singular.is_some_and(|w| w.contains("wrist aligned"))).collect();
        assert!(!aligned.is_empty(), "{name}: {found:?}");
        assert!(aligned.iter().any(|s| (s.q[free] - current[free]).abs() < 1e-9), "{name}: joint {} moved: {aligned:?}", free + 1);
        for s in &found {
            let p = chain.fk(&s.q).unwrap();
            let (dp, dr) = ((p.translation.vector - pose.translation.vector).norm(), p.rotation.angle_to(&pose.rotation));
            assert!(dp < 1e-9 && dr < 1e-9, "{name}: {dp:e} m, {dr:e} rad: {s:?}");
        }
    }
}

#[test]
fn out_of_reach_and_limits_that_exclude_every_branch_are_refused_with_the_reason() {
    let mut solver = Solver::for_chain(&ur5());
    let far = Target::pose(&Isometry3::translation(3.0, 0.0, 0.5));
    let e = solver.solve_all(&far, &[0.0; 6], &ik::NumericalOptions::default()).unwrap_err().to_string();
    assert!(e.contains("outside the workspace") && e.contains("reaches from"), "{e}");
    // Joint 1 held to [0, 0.1] rad: a pose straight behind needs it near π.
    let narrow = wrist_arm(-6.0, 6.0);
    let behind = narrow.fk(&[3.0, 0.3, 0.4, 0.2, 0.5, 0.1]).unwrap();
    let mut joints = wrist_joints(-6.0, 6.0);
    joints[0].limits = (0.0, 0.1);
    let held = wrist_chain(&joints);
    let e = Solver::for_chain(&held).solve_all(&Target::pose(&behind), &[0.05; 6], &ik::NumericalOptions::default()).unwrap_err();
    assert!(matches!(e, ik::IkError::JointLimits { .. }) && e.to_string().contains("j1"), "{e}");
}

#[test]
fn a_redundant_arm_gets_the_nearest_solution_and_others_that_restarts_find_each_wrapped() {
    let chain = Chain::new(&Robot::builtin("panda").unwrap(), None).unwrap();
    let mut solver = Solver::for_chain(&chain);
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let opts = ik::NumericalOptions { time_limit: Some(std::time::Duration::from_millis(200)), ..Default::default() };
    let mut several = 0;
    for _ in 0..10 {
        let q = random_q(&chain, &mut rng);
        let pose = chain.fk(&q).unwrap();
        let current = random_q(&chain, &mut rng);
        let found = solver.solve_all(&Target::pose(&pose), &current, &opts).unwrap();
        for (k, s) in found.iter().enumerate() {
            let p = chain.fk(&s.q).unwrap();
            assert!((p.translation.vector - pose.translation.vector).norm() < 1e-5 && p.rotation.angle_to(&pose.rotation) < 1e-5);
            assert!(chain.within_limits(&s.q, 1e-9));
            for o in &found[..k] {
                assert!(o.q.iter().zip(&s.q).any(|(a, b)| (a - b).abs() > 0.1), "two solutions are the same: {:?}", s.q);
                assert!(ik::motion(&chain, &current, &o.q) <= ik::motion(&chain, &current, &s.q), "not nearest first");
            }
        }
        several += usize::from(found.len() > 1);
    }
    assert!(several >= 5, "restarts found other solutions for only {several} of 10 poses");
}

#[test]
fn on_an_industrial_arm_every_branch_an_independent_opw_solver_finds_is_found() {
    use rs_opw_kinematics::kinematic_traits::Kinematics;
    // The IRB 2400's lengths, limits of ±2π so that every branch fits wherever the arm is.
    let chain = opw::chain(opw::IRB2400, TAU);
    let peer = opw::peer(opw::IRB2400);
    let mut solver = Solver::for_chain(&chain);
    assert!(solver.describe().contains("spherical wrist"), "{}", solver.describe());
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    let mut q = || -> Vec<f64> { (0..6).map(|_| rng.random_range(-3.1..3.1)).collect() };
    // The two are the same arm: the same FK.
    for _ in 0..20 {
        let q = q();
        let (ours, theirs) = (chain.fk(&q).unwrap(), peer.forward(&q.clone().try_into().unwrap()));
        let t = theirs.translation;
        assert!((ours.translation.vector - nalgebra::Vector3::new(t.x, t.y, t.z)).norm() < 1e-12);
        let r = theirs.rotation;
        let same = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z));
        assert!(ours.rotation.angle_to(&same) < 1e-9);
    }
    let mut eight = 0;
    for _ in 0..300 {
        let (goal, current) = (q(), q());
        let pose = chain.fk(&goal).unwrap();
        let ours = solver.solve_all(&Target::pose(&pose), &current, &ik::NumericalOptions::default()).unwrap();
        let theirs = peer.inverse(&opw::pose(&pose));
        for t in &theirs {
            assert!(
                ours.iter().any(|s| same_turns(&s.q, t, 1e-6)),
                "rs-opw-kinematics found {t:?} for the pose of {goal:?}, which is none of braco's {:?}",
                ours.iter().map(|s| s.q.to_vec()).collect::<Vec<_>>()
            );
        }
        if theirs.len() == 8 {
            assert_eq!(ours.len(), 8, "the pose of {goal:?}");
            eight += 1;
        }
    }
    assert!(eight > 250, "only {eight} of 300 random poses had 8 branches in rs-opw-kinematics");
}

#[test]
fn a_wrist_centre_on_the_base_axis_keeps_joint_1_where_it_is_and_says_so() {
    // The IRB 2400's lengths have no lateral offset (b = 0): its wrist centre (joint 5's
    // origin) can sit on joint 1's axis, where any base angle serves.
    let l = opw::IRB2400;
    let robot = Robot::from_urdf_str(&opw::urdf(l, TAU), "opw.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap();
    let centre = Chain::new(&robot, Some("l5")).unwrap();
    let chain = opw::chain(l, TAU);
    // Bisect joint 2 until the centre's x is 0 (q1 = 0 keeps y at 0).
    let x = |q2: f64| centre.fk(&[0.0, q2, 0.3, 0.0, 0.0]).unwrap().translation.vector.x;
    let (mut lo, mut hi) = (-1.5, 0.5);
    assert!(x(lo) * x(hi) < 0.0, "no sign change: {} {}", x(lo), x(hi));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if x(lo) * x(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let q = [0.0, 0.5 * (lo + hi), 0.3, 0.4, 0.7, -0.2];
    let pose = chain.fk(&q).unwrap();
    let current = [0.8, -0.2, 0.2, 0.3, 0.6, 0.0];
    let found = Solver::for_chain(&chain).solve_all(&Target::pose(&pose), &current, &ik::NumericalOptions::default()).unwrap();
    assert!(!found.is_empty());
    for s in &found {
        assert_eq!(s.singular, Some("shoulder over the base: joint 1 left where it was"), "{s:?}");
        assert!((s.q[0] - current[0]).abs() < 1e-9, "joint 1 moved: {:?}", s.q);
        let p = chain.fk(&s.q).unwrap();
        assert!((p.translation.vector - pose.translation.vector).norm() < 1e-9 && p.rotation.angle_to(&pose.rotation) < 1e-9);
    }
}

#[test]
fn the_eight_branches_of_a_pose_are_named_once_each_as_their_angles_say() {
    for (name, chain) in [("ur5", ur5()), ("wrist6", wrist_arm(-6.0, 6.0))] {
        let closed = Closed6::new(&chain).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let mut full = 0;
        for _ in 0..200 {
            let q = random_q(&chain, &mut rng);
            let cands = closed.candidates(&chain.fk(&q).unwrap(), &q).unwrap();
            if cands.len() < 8 {
                continue;
            }
            full += 1;
            let mut names: Vec<&str> = cands.iter().map(|c| c.branch).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), 8, "{name}: a branch named twice: {cands:?}");
            for c in &cands {
                // The wrist flips with joint 5's sign; both shoulders of one pose turn the
                // base half a turn apart, each shoulder holding four branches.
                assert_eq!(c.branch.ends_with("_flip"), c.q[4].sin() < 0.0, "{name}: {c:?}");
                let partner = cands.iter().filter(|o| o.branch.starts_with("front") != c.branch.starts_with("front"));
                assert_eq!(partner.count(), 4);
                assert!(c.singular.is_none(), "{c:?}");
            }
        }
        assert!(full > 150, "{name}: only {full} of 200 random poses had 8 branches");
    }
}

#[test]
fn a_ur5_elbow_stretched_straight_gives_one_elbow_per_shoulder_and_wrist_named_stretched() {
    let chain = ur5();
    let q = [0.3, -1.1, 0.0, -0.4, 0.9, 0.2];
    let pose = chain.fk(&q).unwrap();
    let found = Solver::for_chain(&chain).solve_all(&Target::pose(&pose), &q, &ik::NumericalOptions::default()).unwrap();
    assert!(same_turns(&found[0].q, &q, 1e-6), "the arm's own pose is not first: {found:?}");
    let stretched: Vec<_> = found.iter().filter(|s| s.singular == Some("elbow stretched")).collect();
    assert!(!stretched.is_empty() && stretched.len() <= 4, "{found:?}");
    for s in &found {
        let p = chain.fk(&s.q).unwrap();
        assert!((p.translation.vector - pose.translation.vector).norm() < 1e-9 && p.rotation.angle_to(&pose.rotation) < 1e-9);
    }
}

/// An arm of random lengths and offsets, the base tilted and the link frames turned about
/// their joints' axes, so that no axis lies along a root frame axis and q5 = 0 is not where
/// the wrist is aligned: of the UR family (joints 2–4 parallel, axis 5 across them, axis 6
/// across 5 and meeting it) or with a spherical wrist (roll–pitch–roll about one point).
fn random_arm_urdf(rng: &mut impl Rng, family: Family) -> String {
    let mut len = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let (d1, s, a2, s2, a3, d4, d5, d6) =
        (len(0.05, 0.2), len(0.05, 0.15), len(0.2, 0.6), len(0.0, 0.05), len(0.2, 0.5), len(0.05, 0.15), len(0.05, 0.12), len(0.05, 0.1));
    let (tilt, turn2, turn3, turn5) = ([len(-0.4, 0.4), len(-0.4, 0.4), len(-3.0, 3.0)], len(-3.0, 3.0), len(-3.0, 3.0), len(-3.0, 3.0));
    let (y, z) = ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let joint = |xyz, rpy, axis| Joint { rpy, ..Joint::at(xyz, axis, (-6.2, 6.2)) };
    let mut joints =
        vec![joint([0.0, 0.0, d1], tilt, z), joint([0.0, s, 0.0], [0.0, turn2, 0.0], y), joint([0.0, -s2, a2], [0.0, turn3, 0.0], y)];
    let tool = match family {
        Family::ThreeParallel => {
            joints.extend([
                joint([0.0, d4, a3], [0.0; 3], y),
                joint([0.0, 0.0, d5], [0.0, 0.0, turn5], z),
                joint([0.0, d6, 0.0], [0.0; 3], y),
            ]);
            [0.0, 0.08, 0.0]
        }
        Family::SphericalWrist => {
            joints.extend([
                joint([0.0, d4, a3], [0.0; 3], z),
                joint([0.0, 0.0, d5], [0.0, 0.0, turn5], y),
                joint([0.0; 3], [0.0, turn3, 0.0], z),
            ]);
            [0.0, 0.0, 0.1]
        }
    };
    serial::urdf("random6", &joints, 3.0, Some(tool))
}

#[test]
fn arms_of_either_family_of_any_lengths_and_tilt_are_solved_on_every_branch_named_once_each() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(21);
    for (arm, family) in [Family::ThreeParallel, Family::SphericalWrist].into_iter().cycle().take(8).enumerate() {
        let text = random_arm_urdf(&mut rng, family);
        let robot = Robot::from_urdf_str(&text, "ur_like.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap();
        let chain = Chain::new(&robot, Some("tool")).unwrap();
        let closed = Closed6::new(&chain).unwrap_or_else(|e| panic!("arm {arm}: {e}\n{text}"));
        assert_eq!(closed.family(), family, "arm {arm}");
        let (mut full, mut poses) = (0, 0);
        for _ in 0..100 {
            let q = random_q(&chain, &mut rng);
            let pose = chain.fk(&q).unwrap();
            let current = random_q(&chain, &mut rng);
            let found = closed.solve(&pose, &current, &ik::Tolerance::default()).unwrap();
            poses += 1;
            assert!(found.iter().any(|s| same_turns(&s.q, &q, 1e-6)), "arm {arm}: the pose of {q:?} was not solved back to it\n{text}");
            for s in &found {
                let p = chain.fk(&s.q).unwrap();
                assert!(
                    (p.translation.vector - pose.translation.vector).norm() < 1e-9 && p.rotation.angle_to(&pose.rotation) < 1e-9,
                    "arm {arm}: {s:?}"
                );
            }
            if found.len() == 8 {
                full += 1;
                let mut names: Vec<_> = found.iter().map(|s| s.branch).collect();
                names.sort_unstable();
                names.dedup();
                assert_eq!(names.len(), 8, "arm {arm}: a branch named twice: {found:?}");
            }
        }
        assert!(full * 2 > poses, "arm {arm}: only {full} of {poses} random poses had 8 branches");
    }
}
