//! The UR5's closed-form IK in a loop, for counting its instructions: on a shared machine
//! wall-clock times wander by a factor of two from run to run, and callgrind's count of
//! instructions does not (docs/benchmarks.md, "6-DOF IK").
//!
//!     cargo build --release -p braco-kinematics --example closed_form_loop
//!     N=10000 valgrind --tool=callgrind --callgrind-out-file=cg.out \
//!         target/release/examples/closed_form_loop ordered
//!
//! Modes: `candidates` (the branches' angles alone), `checked` (every branch wrapped and
//! confirmed by FK: `Closed6::solve`), `ordered` (that ordered by the motion: what the IK
//! node runs, `Solver::solve_all`); and on a spherical-wrist arm (the IRB 2400's lengths),
//! `irb2400` (braco, as `ordered`) and `irb2400-peer` (rs-opw-kinematics'
//! `inverse_continuing`: every branch, checked by its FK, ordered nearest). It prints the
//! best of 20 batches' time per call.

use std::hint::black_box;

use braco_kinematics::{ik, ik6::Closed6, Chain};
use braco_robot::Robot;
use rs_opw_kinematics::kinematic_traits::Kinematics;

#[path = "../tests/support/opw.rs"]
mod opw;
#[path = "../tests/support/serial.rs"]
mod serial;

fn main() {
    let ur5 = Chain::new(&Robot::builtin("ur5").expect("a built-in robot"), None).expect("the UR5's chain");
    let closed = Closed6::new(&ur5).expect("the UR5 has three parallel axes");
    let pose = ur5.fk_unchecked(&[0.3, -1.1, 1.2, -0.4, 0.9, 0.2]);
    let from = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0];
    let mut solver = ik::Solver::Closed6(Box::new(closed.clone()));
    let opts = ik::NumericalOptions::default();
    let irb = opw::chain(opw::IRB2400, std::f64::consts::TAU);
    let irb_pose = irb.fk_unchecked(&[0.3, -0.4, 0.5, -0.4, 0.9, 0.2]);
    let irb_from = [0.0, -0.3, 0.4, 0.0, 1.0, 0.0];
    let mut irb_solver = ik::Solver::for_chain(&irb);
    let (peer, peer_pose) = (opw::peer(opw::IRB2400), opw::pose(&irb_pose));
    let mode = std::env::args().nth(1).unwrap_or_else(|| "ordered".into());
    let n: usize = std::env::var("N").ok().and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let batch = (n / 20).max(1);
    let mut best = f64::INFINITY;
    for _ in 0..20 {
        let start = std::time::Instant::now();
        for _ in 0..batch {
            let found = match mode.as_str() {
                "candidates" => closed.candidates(black_box(&pose), &from).map(|c| c.len()),
                "checked" => closed.solve(black_box(&pose), &from, &opts.tolerance).map(|s| s.len()),
                "irb2400" => irb_solver.solve_all(black_box(&ik::Target::pose(&irb_pose)), &irb_from, &opts).map(|s| s.len()),
                "irb2400-peer" => Ok(peer.inverse_continuing(black_box(&peer_pose), &irb_from).len()),
                _ => solver.solve_all(black_box(&ik::Target::pose(&pose)), &from, &opts).map(|s| s.len()),
            };
            black_box(found.ok());
        }
        best = best.min(start.elapsed().as_secs_f64() * 1e6 / batch as f64);
    }
    println!("{mode}: {best:.3} µs per call (best of 20 batches of {batch})");
}
