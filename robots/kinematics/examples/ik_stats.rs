//! Iterations and restarts the numerical IK needs on 500 random full-pose targets.
//!
//!     MI=20 cargo run --release -p braco-kinematics --example ik_stats   # MI: iterations per attempt

use braco_kinematics::{ik, Chain};
use rand::{Rng, SeedableRng};
fn main() {
    for name in ["ur5", "panda"] {
        let robot = braco_robot::Robot::builtin(name).unwrap();
        let chain = Chain::new(&robot, None).unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(42);
        let mut solver = ik::Numerical::new(&chain);
        let mi: usize = std::env::var("MI").ok().and_then(|s| s.parse().ok()).unwrap_or(100);
        let opts = ik::NumericalOptions {
            time_limit: Some(std::time::Duration::from_millis(5)),
            max_restarts: usize::MAX,
            max_iterations: mi,
            ..Default::default()
        };
        let (mut its, mut rs, mut fails, mut t) = (vec![], vec![], 0, 0.0);
        for _ in 0..500 {
            let q: Vec<f64> = chain.joints().iter().map(|j| rng.random_range(j.lower..=j.upper)).collect();
            let target = ik::Target::pose(&chain.fk_unchecked(&q));
            let s = std::time::Instant::now();
            match solver.solve(&target, &chain.mid_limits(), &opts) {
                Ok(s) => {
                    its.push(s.iterations);
                    rs.push(s.restarts);
                }
                Err(_) => fails += 1,
            }
            t += s.elapsed().as_secs_f64();
        }
        its.sort();
        rs.sort();
        println!(
            "{name}: fails {fails}, mean {:.1} µs, iterations median {} p90 {} max {}, restarts median {} p90 {} max {}",
            t / 500.0 * 1e6,
            its[its.len() / 2],
            its[its.len() * 9 / 10],
            its[its.len() - 1],
            rs[rs.len() / 2],
            rs[rs.len() * 9 / 10],
            rs[rs.len() - 1]
        );
    }
}
