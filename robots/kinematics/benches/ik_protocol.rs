//! The TRAC-IK evaluation protocol (Beeson & Ames, "TRAC-IK", Humanoids 2015): random joint
//! configurations within limits (fixed seed) → FK → full-pose IK, from the nominal
//! (mid-limit) seed and from a random seed; success = position error < 1e-5 m and rotation
//! error < 1e-5 rad, inside limits; 5 ms timeout; single thread. `k`'s Jacobian IK runs on the
//! same targets.
//!
//!     cargo bench -p braco-kinematics --bench ik_protocol            # 10,000 samples
//!     BRACO_IK_SAMPLES=1000 cargo bench -p braco-kinematics --bench ik_protocol

use std::time::{Duration, Instant};

use braco_kinematics::{ik, Chain};
use braco_robot::Robot;
use rand::{Rng, SeedableRng};

fn stats(name: &str, times: &mut [f64], ok: usize, n: usize) {
    times.sort_by(f64::total_cmp);
    let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
    let pct = |p: f64| times.get(((times.len() as f64 - 1.0) * p) as usize).copied().unwrap_or(f64::NAN);
    println!(
        "{name:<34} success {:>7.3} %  mean {:>8.1} µs  median {:>8.1} µs  p99 {:>8.1} µs",
        100.0 * ok as f64 / n as f64,
        mean,
        pct(0.5),
        pct(0.99)
    );
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let n: usize = std::env::var("BRACO_IK_SAMPLES").ok().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    for name in ["ur5", "panda"] {
        let robot = Robot::builtin(name).unwrap();
        let chain = Chain::new(&robot, None).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(42);
        let sample =
            |rng: &mut rand::rngs::StdRng| -> Vec<f64> { chain.joints().iter().map(|j| rng.random_range(j.lower..=j.upper)).collect() };
        let targets: Vec<Vec<f64>> = (0..n).map(|_| sample(&mut rng)).collect();
        let randoms: Vec<Vec<f64>> = (0..n).map(|_| sample(&mut rng)).collect();
        let mut solver = ik::Numerical::new(&chain);
        let opts = ik::NumericalOptions { time_limit: Some(Duration::from_millis(5)), max_restarts: usize::MAX, ..Default::default() };
        println!("\n{name} ({} DOF), {n} targets", chain.dof());
        for (label, seeds) in [("nominal seed", None), ("random seed", Some(&randoms))] {
            let (mut times, mut ok) = (Vec::with_capacity(n), 0);
            for (i, q) in targets.iter().enumerate() {
                let target = ik::Target::pose(&chain.fk_unchecked(q));
                let seed = seeds.map_or_else(|| chain.mid_limits(), |s| s[i].clone());
                let t = Instant::now();
                let r = solver.solve(&target, &seed, &opts);
                times.push(t.elapsed().as_secs_f64() * 1e6);
                ok += r.is_ok() as usize;
            }
            stats(&format!("braco DLS+restarts, {label}"), &mut times, ok, n);
        }
        if let Ok(closed) = braco_kinematics::ik6::Closed6::new(&chain) {
            // The closed form: success when a branch holds the pose, every branch checked by FK.
            let mut all = ik::Solver::Closed6(Box::new(closed));
            let (mut times, mut ok) = (Vec::with_capacity(n), 0);
            // The motion each way takes from random current joints, against the smallest any
            // branch needs (wrapped): the closed form executes the first of its ordered list,
            // the numerical solver what its descent from the current joints found.
            let (mut ratio_closed, mut ratio_numerical, mut counted) = (0.0, 0.0, 0);
            for (i, q) in targets.iter().enumerate() {
                let target = ik::Target::pose(&chain.fk_unchecked(q));
                let t = Instant::now();
                let r = all.solve_all(&target, &randoms[i], &opts);
                times.push(t.elapsed().as_secs_f64() * 1e6);
                ok += r.is_ok() as usize;
                if let (Ok(s), true) = (&r, i < 1000) {
                    let least = s[0].motion;
                    // The numerical answer as the IK node used to carry it out: not wrapped.
                    if let Ok(numerical) = solver.solve(&target, &randoms[i], &opts) {
                        if least > 1e-9 {
                            ratio_closed += 1.0;
                            ratio_numerical += ik::motion(&chain, &randoms[i], &numerical.q) / least;
                            counted += 1;
                        }
                    }
                }
            }
            stats("braco closed form, every branch", &mut times, ok, n);
            println!(
                "motion from random current joints over {counted} targets, against the least any branch needs: closed form {:.3}×, numerical from the current joints {:.3}× (mean ratio)",
                ratio_closed / counted.max(1) as f64,
                ratio_numerical / counted.max(1) as f64
            );
        }
        // k's JacobianIkSolver on the first targets (it has no restarts: one descent each).
        let dir = std::env::temp_dir().join("braco-bench-urdf");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{name}.urdf"));
        std::fs::write(&path, &robot.urdf).unwrap();
        let kchain = k::Chain::<f64>::from_urdf_file(&path).unwrap();
        let arm = k::SerialChain::from_end(kchain.find_link(chain.tip_name()).unwrap());
        let ksolver = k::JacobianIkSolver::new(1e-5, 1e-5, 0.5, 100);
        let kn = n.min(2000);
        use k::InverseKinematicsSolver;
        for (label, seeds) in [("nominal", None), ("random", Some(&randoms))] {
            let (mut times, mut ok) = (Vec::with_capacity(kn), 0);
            for (i, q) in targets.iter().take(kn).enumerate() {
                arm.set_joint_positions_unchecked(q);
                arm.update_transforms();
                let target = arm.end_transform();
                arm.set_joint_positions_unchecked(&seeds.map_or_else(|| chain.mid_limits(), |s| s[i].clone()));
                let t = Instant::now();
                let r = ksolver.solve(&arm, &target);
                times.push(t.elapsed().as_secs_f64() * 1e6);
                ok += r.is_ok() as usize;
            }
            stats(&format!("k JacobianIkSolver, {label} ({kn})"), &mut times, ok, kn);
        }
    }
}
