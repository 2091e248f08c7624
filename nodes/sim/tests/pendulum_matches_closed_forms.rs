//! A single-link pendulum against closed forms: period (small and large angle), energy,
//! static holding torque, damping decay, position limits and effort saturation.

use braco_robot::{Robot, SearchPath};
use braco_sim::{Sim, SimConfig, SimError, STANDARD_GRAVITY as G};

const L: f64 = 1.0; // m, pivot to centre of mass
const M: f64 = 1.0; // kg
const I_COM: f64 = 0.001; // kg·m², a 5 cm ball: 2/5 m r²

fn pendulum(limits: (f64, f64), effort: f64, damping: f64) -> Robot {
    let urdf = format!(
        r#"<robot name="pendulum">
  <link name="world"/>
  <link name="bob"><inertial><origin xyz="0 0 -{L}"/><mass value="{M}"/><inertia ixx="{I_COM}" ixy="0" ixz="0" iyy="{I_COM}" iyz="0" izz="{I_COM}"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="world"/><child link="bob"/><origin xyz="0 0 2"/><axis xyz="0 1 0"/>
    <limit lower="{}" upper="{}" effort="{effort}" velocity="100"/><dynamics damping="{damping}" friction="0"/></joint>
</robot>"#,
        limits.0, limits.1
    );
    Robot::from_urdf_str(&urdf, "pendulum.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap()
}

fn i_pivot() -> f64 {
    I_COM + M * L * L
}

/// Complete elliptic integral of the first kind, K(k), by the arithmetic–geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0, (1.0 - k * k).sqrt());
    for _ in 0..30 {
        (a, b) = ((a + b) / 2.0, (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Period from the times the angle crosses zero going down.
fn measured_period(sim: &mut Sim, seconds: f64) -> f64 {
    let mut crossings = Vec::new();
    let mut prev = sim.positions()[0];
    while sim.time() < seconds {
        sim.step();
        let q = sim.positions()[0];
        if prev > 0.0 && q <= 0.0 {
            crossings.push(sim.time() - sim.config().dt * q / (q - prev));
        }
        prev = q;
    }
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

fn config() -> SimConfig {
    SimConfig { ground: false, ..SimConfig::default() }
}

#[test]
fn small_swings_have_the_textbook_period() {
    let mut sim = Sim::with_positions(&pendulum((-10.0, 10.0), 100.0, 0.0), config(), &[0.01]).unwrap();
    let expected = 2.0 * std::f64::consts::PI * (i_pivot() / (M * G * L)).sqrt();
    let t = measured_period(&mut sim, 10.0);
    assert!((t / expected - 1.0).abs() < 1e-3, "period {t} s, expected {expected} s");
}

#[test]
fn large_swings_follow_the_elliptic_integral() {
    let theta0: f64 = 2.0; // rad, ~115°
    let mut sim = Sim::with_positions(&pendulum((-10.0, 10.0), 100.0, 0.0), config(), &[theta0]).unwrap();
    let expected = 4.0 * (i_pivot() / (M * G * L)).sqrt() * elliptic_k((theta0 / 2.0).sin());
    let t = measured_period(&mut sim, 12.0);
    assert!((t / expected - 1.0).abs() < 2e-3, "period {t} s, expected {expected} s");
}

#[test]
fn energy_stays_bounded_without_damping() {
    let mut sim = Sim::with_positions(&pendulum((-10.0, 10.0), 100.0, 0.0), config(), &[1.0]).unwrap();
    let energy = |s: &Sim| 0.5 * i_pivot() * s.velocities()[0].powi(2) - M * G * L * s.positions()[0].cos();
    let e0 = energy(&sim);
    let swing = M * G * L * (1.0 - 1.0f64.cos());
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        sim.step();
        worst = worst.max((energy(&sim) - e0).abs());
    }
    assert!(worst < 0.01 * swing, "energy drifted by {worst} J of a {swing} J swing in 10 s");
}

#[test]
fn the_static_torque_holds_the_pendulum_still() {
    let q = 0.7;
    let mut sim = Sim::with_positions(&pendulum((-10.0, 10.0), 100.0, 0.0), config(), &[q]).unwrap();
    // Gravity's torque about the hinge is -m g l sin q (q from hanging straight down).
    sim.set_all_efforts(&[M * G * L * q.sin()]).unwrap();
    for _ in 0..2000 {
        sim.step();
    }
    assert!((sim.positions()[0] - q).abs() < 1e-4, "drifted to {}", sim.positions()[0]);
}

#[test]
fn damping_decays_the_swing_exponentially() {
    let b = 0.2; // N·m·s/rad
    let mut sim = Sim::with_positions(&pendulum((-10.0, 10.0), 100.0, b), config(), &[0.05]).unwrap();
    let mut peaks = Vec::new();
    let (mut a, mut c) = (sim.positions()[0], sim.positions()[0]);
    while sim.time() < 8.0 {
        sim.step();
        let n = sim.positions()[0];
        if c > a && c > n && c > 0.0 {
            peaks.push((sim.time(), c));
        }
        (a, c) = (c, n);
    }
    let (t0, p0) = peaks[0];
    let (t1, p1) = peaks[peaks.len() - 1];
    let rate = (p0 / p1).ln() / (t1 - t0);
    let expected = b / (2.0 * i_pivot());
    assert!((rate / expected - 1.0).abs() < 0.02, "decay {rate} 1/s, expected {expected} 1/s");
}

#[test]
fn position_limits_hold() {
    let mut sim = Sim::with_positions(&pendulum((0.2, 1.0), 100.0, 0.0), config(), &[0.9]).unwrap();
    let mut lowest = f64::INFINITY;
    for _ in 0..3000 {
        sim.step();
        lowest = lowest.min(sim.positions()[0]);
    }
    assert!(lowest > 0.2 - 0.01, "went to {lowest}, below the 0.2 limit");
}

#[test]
fn efforts_saturate_at_the_urdf_limit() {
    let mut sim = Sim::with_positions(&pendulum((-10.0, 10.0), 10.0, 0.0), config(), &[0.0]).unwrap();
    sim.set_all_efforts(&[5000.0]).unwrap();
    sim.step();
    assert_eq!(sim.applied_efforts()[0], 10.0);
}

#[test]
fn bad_efforts_are_refused_and_change_nothing() {
    let mut sim = Sim::new(&pendulum((-10.0, 10.0), 10.0, 0.0), config()).unwrap();
    sim.set_all_efforts(&[1.0]).unwrap();
    let e = sim.set_efforts(&["elbow".into()], &[1.0]).unwrap_err();
    assert!(e.to_string().contains("no joint `elbow`") && e.to_string().contains("hinge"), "{e}");
    assert!(matches!(sim.set_all_efforts(&[f64::NAN]), Err(SimError::NotFinite { .. })));
    assert!(matches!(sim.set_efforts(&["hinge".into()], &[1.0, 2.0]), Err(SimError::LengthMismatch { .. })));
    sim.step();
    assert_eq!(sim.applied_efforts()[0], 1.0);
}

#[test]
fn a_massless_moving_link_is_named() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#;
    let robot = Robot::from_urdf_str(urdf, "r.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap();
    let e = Sim::new(&robot, config()).err().unwrap();
    assert!(e.to_string().contains("link `b` moves (joint `j`) but it and the links below it have no mass"), "{e}");
}

#[test]
fn every_built_in_arm_builds_and_falls_under_gravity() {
    for name in ["arm_model", "ur5", "panda"] {
        let robot = Robot::builtin(name).unwrap();
        // Off the upright balance (arm_model at zero stands straight up, exactly balanced).
        let q0 = vec![0.2; robot.movable_joints().len()];
        let mut sim = Sim::with_positions(&robot, SimConfig::default(), &q0).unwrap();
        assert!(sim.positions().iter().zip(&q0).all(|(a, b)| (a - b).abs() < 1e-9), "{name} starts at {:?}", sim.positions());
        assert_eq!(sim.joint_names(), robot.movable_joint_names());
        let start = sim.positions();
        for _ in 0..200 {
            sim.step();
        }
        assert!(sim.positions().iter().all(|q| q.is_finite()), "{name}");
        assert!(sim.positions() != start, "{name} did not move under gravity with zero effort");
        assert_eq!(sim.link_poses().len(), robot.links.len());
    }
}

#[test]
fn gravity_torques_hold_every_built_in_arm_still() {
    for name in ["arm_model", "ur5", "panda"] {
        let robot = Robot::builtin(name).unwrap();
        let chain = braco_kinematics::Chain::new(&robot, None).unwrap();
        let q0 = chain.mid_limits().iter().map(|v| v + 0.3).collect::<Vec<_>>();
        let mut sim = Sim::with_positions(&robot, SimConfig { ground: false, ..SimConfig::default() }, &q0).unwrap();
        let tau = braco_kinematics::gravity_torques(&robot, &q0, nalgebra::Vector3::new(0.0, 0.0, -G)).unwrap();
        sim.set_all_efforts(&tau).unwrap();
        for _ in 0..200 {
            sim.step();
        }
        let drift = sim.positions().iter().zip(&q0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-3, "{name} drifted {drift} rad in 0.2 s under its static gravity torques");
    }
}

/// The same pendulum with its mass split: a rod link on the hinge carries half, and a bob
/// link fixed to the rod (with a rotated joint origin and inertial frame) carries the other
/// half. The simulator folds the fixed link into the rod's body; the period is the compound
/// pendulum's, and the folded link's pose is the rod's pose times its fixed offset.
#[test]
fn a_link_on_a_fixed_joint_swings_as_part_of_its_parent() {
    let urdf = format!(
        r#"<robot name="split">
  <link name="world"/>
  <link name="rod"><inertial><origin xyz="0 0 -0.5"/><mass value="0.5"/><inertia ixx="{I_COM}" ixy="0" ixz="0" iyy="{I_COM}" iyz="0" izz="{I_COM}"/></inertial></link>
  <link name="bob"><inertial><origin xyz="0.25 0 0" rpy="0.3 0.2 0.1"/><mass value="0.5"/><inertia ixx="{I_COM}" ixy="0" ixz="0" iyy="{I_COM}" iyz="0" izz="{I_COM}"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="world"/><child link="rod"/><origin xyz="0 0 2"/><axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="100" velocity="100"/></joint>
  <joint name="weld" type="fixed"><parent link="rod"/><child link="bob"/><origin xyz="0 0 -1" rpy="0 1.5707963267948966 0"/></joint>
</robot>"#
    );
    let robot = Robot::from_urdf_str(&urdf, "split.urdf".as_ref(), ".".as_ref(), &SearchPath::default(), true).unwrap();
    let mut sim = Sim::with_positions(&robot, config(), &[0.01]).unwrap();
    // The bob's centre of mass: 0.25 m along the bob's x, which the weld turns to −z.
    let (m1, l1, m2, l2) = (0.5, 0.5, 0.5, 1.25);
    let (m, l) = (m1 + m2, (m1 * l1 + m2 * l2) / (m1 + m2));
    let i_pivot = 2.0 * I_COM + m1 * l1 * l1 + m2 * l2 * l2;
    let expected = 2.0 * std::f64::consts::PI * (i_pivot / (m * G * l)).sqrt();
    let t = measured_period(&mut sim, 10.0);
    assert!((t - expected).abs() / expected < 2e-3, "period {t} s, the compound pendulum's {expected} s");

    let poses: std::collections::HashMap<String, nalgebra::Isometry3<f64>> = sim.link_poses().into_iter().collect();
    let weld = robot.joints.iter().find(|j| j.name == "weld").unwrap().origin;
    let expected_bob = poses["rod"] * weld;
    assert!((poses["bob"].translation.vector - expected_bob.translation.vector).norm() < 1e-12);
    assert!(poses["bob"].rotation.angle_to(&expected_bob.rotation) < 1e-12);
}
