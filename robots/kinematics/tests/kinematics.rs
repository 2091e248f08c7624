//! FK against hand-derived closed forms, Jacobian against finite differences, DH tables
//! against FK, and IK round trips on every built-in arm.

use braco_kinematics::{dh, ik, link_poses, Chain};
use braco_robot::Robot;
use nalgebra::{Isometry3, Matrix6xX, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};

#[path = "support/serial.rs"]
mod serial;

fn chain(name: &str) -> Chain {
    Chain::new(&Robot::builtin(name).unwrap(), None).unwrap()
}

fn random_q(chain: &Chain, rng: &mut impl Rng) -> Vec<f64> {
    chain.joints().iter().map(|j| rng.random_range(j.lower.max(-3.0)..=j.upper.min(3.0))).collect()
}

#[test]
fn arm_model_fk_matches_the_closed_form_by_hand() {
    // Shoulder at h = 0.5 + 0.5 + 0.4 = 1.4 m; links 1.0 and 0.8 m, pitching about y.
    // r = L1 sin q2 + L2 sin(q2 + q3), z = 1.4 + L1 cos q2 + L2 cos(q2 + q3), x = r cos q1, y = r sin q1.
    let c = chain("arm_model");
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    for _ in 0..200 {
        let q = random_q(&c, &mut rng);
        let r = 1.0 * q[1].sin() + 0.8 * (q[1] + q[2]).sin();
        let expect = Vector3::new(r * q[0].cos(), r * q[0].sin(), 1.4 + q[1].cos() + 0.8 * (q[1] + q[2]).cos());
        let got = c.fk(&q).unwrap().translation.vector;
        assert!((got - expect).norm() < 1e-12, "q = {q:?}: {got} vs {expect}");
    }
}

/// The textbook standard-DH product, written out independently of the crate.
fn dh_product(rows: &[(f64, f64, f64)], q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    for (&(d, a, alpha), &theta) in rows.iter().zip(q) {
        let (ct, st, ca, sa) = (theta.cos(), theta.sin(), alpha.cos(), alpha.sin());
        let m = nalgebra::Matrix4::new(ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0.0, sa, ca, d, 0.0, 0.0, 0.0, 1.0);
        let rot = nalgebra::Rotation3::from_matrix_unchecked(m.fixed_view::<3, 3>(0, 0).into_owned());
        t *=
            Isometry3::from_parts(nalgebra::Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), UnitQuaternion::from_rotation_matrix(&rot));
    }
    t
}

#[test]
fn ur5_fk_matches_its_published_dh_table() {
    use std::f64::consts::FRAC_PI_2;
    // Universal Robots' UR5 table (d, a, alpha).
    let rows = [
        (0.089159, 0.0, FRAC_PI_2),
        (0.0, -0.425, 0.0),
        (0.0, -0.39225, 0.0),
        (0.10915, 0.0, FRAC_PI_2),
        (0.09465, 0.0, -FRAC_PI_2),
        (0.0823, 0.0, 0.0),
    ];
    let c = chain("ur5");
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    for _ in 0..200 {
        let q = random_q(&c, &mut rng);
        let a = c.fk(&q).unwrap();
        let b = dh_product(&rows, &q);
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-9, "{q:?}");
        assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
    }
}

#[test]
fn jacobian_matches_finite_differences_on_every_arm() {
    for name in ["arm_model", "ur5", "panda"] {
        let c = chain(name);
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut jac = Matrix6xX::zeros(c.dof());
        for _ in 0..50 {
            let q = random_q(&c, &mut rng);
            c.jacobian_into(&q, &mut jac);
            let h = 1e-6;
            let t0 = c.fk(&q).unwrap();
            for k in 0..c.dof() {
                let mut q2 = q.clone();
                q2[k] += h;
                let t1 = c.fk(&q2).unwrap();
                let dv = (t1.translation.vector - t0.translation.vector) / h;
                let dw = (t1.rotation * t0.rotation.inverse()).scaled_axis() / h;
                let col = jac.column(k);
                assert!((col.fixed_rows::<3>(0) - dv).norm() < 1e-5, "{name} joint {k} linear");
                assert!((col.fixed_rows::<3>(3) - dw).norm() < 1e-5, "{name} joint {k} angular");
            }
        }
    }
}

#[test]
fn extracted_dh_tables_reproduce_fk_in_both_conventions() {
    for name in ["arm_model", "ur5", "panda"] {
        let c = chain(name);
        let (s, m) = (dh::standard(&c), dh::modified(&c));
        let mut rng = rand::rngs::StdRng::seed_from_u64(4);
        for _ in 0..100 {
            let q = random_q(&c, &mut rng);
            let t = c.fk(&q).unwrap();
            for table in [&s, &m] {
                let u = table.fk(&q);
                assert!((t.translation.vector - u.translation.vector).norm() < 1e-9, "{name} {:?}", table.convention);
                assert!(t.rotation.angle_to(&u.rotation) < 1e-9, "{name} {:?}", table.convention);
            }
        }
    }
}

#[test]
fn ur5_extracted_dh_table_has_the_published_link_lengths() {
    let t = dh::standard(&chain("ur5"));
    let a: Vec<f64> = t.rows.iter().map(|r| r.a.abs()).collect();
    let d: Vec<f64> = t.rows.iter().map(|r| r.d.abs()).collect();
    for (got, want) in a.iter().zip([0.0, 0.425, 0.39225, 0.0, 0.0, 0.0]) {
        assert!((got - want).abs() < 1e-9, "a = {a:?}");
    }
    for (got, want) in d.iter().zip([0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823]) {
        assert!((got - want).abs() < 1e-9, "d = {d:?}");
    }
}

#[test]
fn geometric_ik_gives_every_branch_and_each_passes_the_fk_check() {
    let c = chain("arm_model");
    let solver = ik::Geometric3Dof::new(&c).unwrap();
    let tol = ik::Tolerance::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut four = 0;
    for _ in 0..500 {
        let q = random_q(&c, &mut rng);
        let target = ik::Target { position: c.fk(&q).unwrap().translation.vector, orientation: None };
        let sols = solver.solve_all(&target, &q, &tol).unwrap();
        assert!(sols.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6)), "the original q {q:?} is not among {sols:?}");
        for s in &sols {
            let p = c.fk(&s.q).unwrap().translation.vector;
            assert!((p - target.position).norm() < 1e-9);
        }
        // Nearest first: the first solution is the original configuration.
        assert!(sols[0].q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6));
        if sols.len() == 4 {
            four += 1;
        }
    }
    assert!(four > 50, "only {four} targets had all four branches");
}

#[test]
fn geometric_ik_names_why_a_target_is_unreachable() {
    let solver = ik::Geometric3Dof::new(&chain("arm_model")).unwrap();
    let e = solver.solve_all(&ik::Target::position(5.0, 0.0, 1.4), &[0.0; 3], &ik::Tolerance::default()).unwrap_err();
    assert!(matches!(e, ik::IkError::OutsideWorkspace { .. }), "{e}");
    assert!(e.to_string().contains("reaches from"), "{e}");
}

#[test]
fn numerical_ik_round_trips_full_poses_on_the_six_and_seven_dof_arms() {
    for name in ["ur5", "panda"] {
        let c = chain(name);
        let mut solver = ik::Numerical::new(&c);
        let mut rng = rand::rngs::StdRng::seed_from_u64(6);
        let opts = ik::NumericalOptions { time_limit: None, ..Default::default() };
        let mut ok = 0;
        for _ in 0..100 {
            let q = random_q(&c, &mut rng);
            let target = ik::Target::pose(&c.fk(&q).unwrap());
            if let Ok(s) = solver.solve(&target, &c.mid_limits(), &opts) {
                let t = c.fk(&s.q).unwrap();
                assert!((t.translation.vector - target.position).norm() < 1e-5);
                assert!(c.within_limits(&s.q, 1e-9));
                ok += 1;
            }
        }
        assert!(ok >= 99, "{name}: {ok}/100 solved");
    }
}

#[test]
fn numerical_ik_reports_an_unreachable_target_with_its_best_error() {
    let c = chain("ur5");
    let mut solver = ik::Numerical::new(&c);
    let opts = ik::NumericalOptions { max_restarts: 3, time_limit: None, ..Default::default() };
    let e = solver.solve(&ik::Target::position(3.0, 0.0, 0.0), &c.mid_limits(), &opts).unwrap_err();
    let ik::IkError::Exhausted { best_position_error, .. } = e else { panic!("{e}") };
    assert!(best_position_error > 1.5);
}

#[test]
fn wrong_joint_counts_and_nan_are_typed_errors() {
    let c = chain("arm_model");
    assert!(c.fk(&[0.0, 0.0]).unwrap_err().to_string().contains("expected 3 joint values (base_to_00, 00_to_01, 01_to_02), got 2"));
    assert!(c.fk(&[0.0, f64::NAN, 0.0]).unwrap_err().to_string().contains("00_to_01"));
}

#[test]
fn link_poses_cover_every_link_and_agree_with_the_chain() {
    let robot = Robot::builtin("panda").unwrap();
    let c = Chain::new(&robot, None).unwrap();
    let q = c.mid_limits();
    let poses = link_poses(&robot, &q).unwrap();
    assert_eq!(poses.len(), robot.links.len());
    let tip = poses[robot.end_effector()];
    let t = c.fk(&q).unwrap();
    assert!((tip.translation.vector - t.translation.vector).norm() < 1e-12);
}

#[test]
fn a_mimic_joint_follows_its_leader_in_link_poses() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robot/tests/xacro");
    let robot = Robot::from_file(&dir.join("features.urdf.xacro"), &braco_robot::SearchPath::default()).unwrap();
    let poses = link_poses(&robot, &[0.0, 0.05]).unwrap();
    let tool = poses[robot.link_id("tool").unwrap()].translation.vector;
    let finger = poses[robot.link_id("finger").unwrap()].translation.vector;
    assert!((tool.z - 0.55).abs() < 1e-12, "prismatic j2 moves the tool up by 0.05: {tool}");
    assert!((finger.x - (-0.05 + 0.01)).abs() < 1e-12, "mimic j3 = -1 * j2 + 0.01 along x: {finger}");
}

#[test]
fn the_nearest_geometric_solution_is_the_first_of_all_branches() {
    let c = chain("arm_model");
    let solver = ik::Geometric3Dof::new(&c).unwrap();
    let tol = ik::Tolerance::default();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for _ in 0..200 {
        let q = random_q(&c, &mut rng);
        let current = random_q(&c, &mut rng);
        let target = ik::Target { position: c.fk(&q).unwrap().translation.vector, orientation: None };
        let all = solver.solve_all(&target, &current, &tol).unwrap();
        let nearest = solver.solve_nearest(&target, &current, &tol).unwrap();
        assert_eq!(nearest.q, all[0].q);
    }
}

#[test]
fn panda_fk_matches_frankas_modified_dh_table() {
    use std::f64::consts::FRAC_PI_2;
    // Franka's table (a_{i-1}, d_i, alpha_{i-1}), Craig's convention, and the flange d = 0.107 m.
    let rows = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -FRAC_PI_2),
        (0.0, 0.316, FRAC_PI_2),
        (0.0825, 0.0, FRAC_PI_2),
        (-0.0825, 0.384, -FRAC_PI_2),
        (0.0, 0.0, FRAC_PI_2),
        (0.088, 0.0, FRAC_PI_2),
    ];
    let c = chain("panda");
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    for _ in 0..200 {
        let q = random_q(&c, &mut rng);
        let mut t = Isometry3::identity();
        for (&(a, d, alpha), &theta) in rows.iter().zip(&q) {
            t *= Isometry3::rotation(Vector3::x() * alpha)
                * Isometry3::translation(a, 0.0, 0.0)
                * Isometry3::rotation(Vector3::z() * theta)
                * Isometry3::translation(0.0, 0.0, d);
        }
        t *= Isometry3::translation(0.0, 0.0, 0.107);
        let got = c.fk(&q).unwrap();
        assert!((got.translation.vector - t.translation.vector).norm() < 1e-9, "{q:?}");
        assert!(got.rotation.angle_to(&t.rotation) < 1e-9);
    }
}

/// The example gripper arm (examples/descriptions/gripper_arm), as published: xacro with
/// load_yaml, COLLADA/OBJ/STL meshes, a mimic finger.
fn gripper_arm() -> Robot {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/descriptions/gripper_arm/urdf/gripper_arm.urdf.xacro");
    Robot::from_file(&path, &braco_robot::SearchPath::default()).unwrap()
}

#[test]
fn the_gripper_arms_fk_to_its_tool_frame_matches_the_closed_form() {
    let robot = gripper_arm();
    let c = Chain::new(&robot, None).unwrap();
    assert_eq!((c.tip_name(), c.joint_names()), ("tool0", vec!["joint1".to_string(), "joint2".into(), "joint3".into()]));
    // Yaw, then two pitches about y: the shoulder 0.1 + 0.3 m up, the upper arm 0.25 m, the
    // forearm 0.2 m and the tool 0.08 m (config/arm.yaml). A z vector of length L pitched by q
    // about y is (L sin q, 0, L cos q).
    let (h, l2, l3) = (0.4, 0.25, 0.2 + 0.08);
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    for _ in 0..500 {
        let q = random_q(&c, &mut rng);
        let r = l2 * q[1].sin() + l3 * (q[1] + q[2]).sin();
        let expected = Vector3::new(r * q[0].cos(), r * q[0].sin(), h + l2 * q[1].cos() + l3 * (q[1] + q[2]).cos());
        let got = c.fk(&q).unwrap();
        assert!((got.translation.vector - expected).norm() < 1e-12, "{q:?}: {} vs {expected}", got.translation.vector);
        let rot =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[0]) * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), q[1] + q[2]);
        assert!(got.rotation.angle_to(&rot) < 1e-12);
    }
}

#[test]
fn the_gripper_arm_has_every_geometric_ik_branch_each_reaching_the_target() {
    let robot = gripper_arm();
    let c = Chain::new(&robot, None).unwrap();
    let solver = ik::Geometric3Dof::new(&c).expect("a yaw-pitch-pitch arm: the geometric solver applies");
    let mut rng = rand::rngs::StdRng::seed_from_u64(14);
    for _ in 0..200 {
        let q = random_q(&c, &mut rng);
        let target = ik::Target { position: c.fk(&q).unwrap().translation.vector, orientation: None };
        let all = solver.solve_all(&target, &q, &ik::Tolerance::default()).unwrap();
        assert!(!all.is_empty());
        for s in &all {
            assert!((c.fk(&s.q).unwrap().translation.vector - target.position).norm() < 1e-6, "{s:?}");
        }
        assert!(
            all.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6)),
            "the configuration it came from is a branch: {q:?} {all:?}"
        );
    }
}

#[test]
fn the_mimic_finger_moves_opposite_its_leader_in_link_poses() {
    let robot = gripper_arm();
    let poses = link_poses(&robot, &[0.0, 0.0, 0.0, 0.02]).unwrap();
    let (left, right) = (poses[robot.link_id("finger_left").unwrap()], poses[robot.link_id("finger_right").unwrap()]);
    // Each starts 0.01 m off the centre and slides 0.02 m outward along its own axis (±y).
    assert!((left.translation.vector.y - 0.03).abs() < 1e-12 && (right.translation.vector.y + 0.03).abs() < 1e-12, "{left} {right}");
}

/// Six revolute joints with random origins (position and rpy) and random unit axes.
fn tilted_arm(rng: &mut impl Rng) -> String {
    let mut r = |lo: f64, hi: f64| rng.random_range(lo..hi);
    let joints: Vec<serial::Joint> = (0..6)
        .map(|_| {
            let axis = Vector3::new(r(-1.0, 1.0), r(-1.0, 1.0), r(-1.0, 1.0)).normalize();
            let xyz = [r(-0.3, 0.3), r(-0.3, 0.3), r(0.0, 0.4)];
            let rpy = [r(-3.0, 3.0), r(-1.5, 1.5), r(-3.0, 3.0)];
            serial::Joint { rpy, ..serial::Joint::at(xyz, axis.into(), (-3.0, 3.0)) }
        })
        .collect();
    serial::urdf("tilted", &joints, 1.0, None)
}

#[test]
fn eight_poses_at_once_are_the_poses_one_by_one() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    // The built-in arms (revolute), and a chain with a prismatic joint.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robot/tests/xacro");
    let slider = Robot::from_file(&dir.join("features.urdf.xacro"), &braco_robot::SearchPath::default()).unwrap();
    let robots = ["ur5", "panda", "arm_model"].map(|n| (n, Robot::builtin(n).unwrap()));
    // And an arm with every origin and axis tilted: DH twists of any angle, offsets everywhere.
    let tilted = Robot::from_urdf_str(&tilted_arm(&mut rng), "tilted.urdf".as_ref(), ".".as_ref(), &Default::default(), true).unwrap();
    let more = [("features.urdf.xacro", &slider), ("tilted", &tilted)];
    for (name, robot) in robots.iter().map(|(n, r)| (*n, r)).chain(more) {
        let chain = Chain::new(robot, None).unwrap();
        let finite = |v: f64, other: f64| if v.is_finite() { v } else { other };
        let qs: Vec<Vec<f64>> = (0..8)
            .map(|_| chain.joints().iter().map(|j| rng.random_range(finite(j.lower, -3.0)..=finite(j.upper, 3.0))).collect())
            .collect();
        let lanes: Vec<[f64; 8]> = (0..chain.dof()).map(|j| std::array::from_fn(|l| qs[l][j])).collect();
        let fk8 = braco_kinematics::dh::Fk8::new(&chain);
        let target = chain.fk_unchecked(&qs[0]);
        for ((q, p), (position, rotation)) in qs.iter().zip(fk8.poses(&lanes)).zip(fk8.errors(&lanes, &target)) {
            let one = chain.fk_unchecked(q);
            assert!((one.translation.vector - p.translation.vector).norm() < 1e-12, "{name}: {one} vs {p}");
            assert!(one.rotation.angle_to(&p.rotation) < 1e-9, "{name}: {one} vs {p}");
            // The errors against one target are the distances of the poses one by one.
            assert!((position - (one.translation.vector - target.translation.vector).norm()).abs() < 1e-12, "{name}");
            assert!((rotation - one.rotation.angle_to(&target.rotation)).abs() < 1e-9, "{name}: {rotation}");
        }
    }
}

#[test]
fn the_numerical_solver_s_answers_repeat_exactly_whatever_the_load_as_its_budget_is_counted() {
    // The numerical solver on the UR5, a position only (redundant: restarts find several
    // answers): the same target, seed and options twice, a busy thread beside the second run.
    let robot = braco_robot::Robot::builtin("ur5").unwrap();
    let chain = braco_kinematics::Chain::new(&robot, None).unwrap();
    let opts = ik::NumericalOptions::default();
    assert!(opts.time_limit.is_none(), "the default budget is counted, not timed");
    let target = ik::Target { position: nalgebra::Vector3::new(0.35, 0.15, 0.3), orientation: None };
    let mut first = ik::Numerical::new(&chain);
    let a = first.solve_many(&target, &chain.mid_limits(), &opts).unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let busy = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut x = 0u64;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
            }
            x
        })
    };
    let mut second = ik::Numerical::new(&chain);
    let b = second.solve_many(&target, &chain.mid_limits(), &opts).unwrap();
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    busy.join().unwrap();
    assert_eq!(a, b);
}
