//! FK, Jacobian and geometric IK, braco against openrr's `k` in the same run.
//!
//!     cargo bench -p braco-kinematics --bench fk_jacobian

use braco_kinematics::{ik, Chain};
use braco_robot::Robot;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Matrix6xX;
use rand::{rngs::StdRng, Rng, SeedableRng};
use std::{f64::consts::PI, hint::black_box};

#[path = "../tests/support/opw.rs"]
mod opw;
#[path = "../tests/support/serial.rs"]
mod serial;

fn k_chain(robot: &Robot, tip: &str) -> k::SerialChain<f64> {
    let dir = std::env::temp_dir().join("braco-bench-urdf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{}.urdf", robot.name));
    std::fs::write(&path, &robot.urdf).unwrap();
    let chain = k::Chain::<f64>::from_urdf_file(&path).unwrap();
    let end = chain.find_link(tip).unwrap();
    k::SerialChain::from_end(end)
}

fn bench(c: &mut Criterion) {
    for name in ["ur5", "panda"] {
        let robot = Robot::builtin(name).unwrap();
        let chain = Chain::new(&robot, None).unwrap();
        // A configuration away from zero: libm's sin_cos takes a short path near 0, and the
        // UR5's mid-limit configuration is all zeros.
        let mut rng = StdRng::seed_from_u64(11);
        let q: Vec<f64> = chain.joints().iter().map(|j| rng.random_range(j.lower.max(-PI)..j.upper.min(PI))).collect();
        let kc = k_chain(&robot, chain.tip_name());
        let mut jac = Matrix6xX::zeros(chain.dof());
        let mut g = c.benchmark_group(format!("{name}_{}dof", chain.dof()));
        g.bench_function("fk/braco", |b| b.iter(|| black_box(chain.fk_unchecked(black_box(&q)))));
        g.bench_function("fk/k", |b| {
            b.iter(|| {
                kc.set_joint_positions_unchecked(black_box(&q));
                black_box(kc.end_transform())
            })
        });
        let q8: Vec<[f64; 8]> = q.iter().map(|v| [*v; 8]).collect();
        // Eight joint vectors at once through the DH table: the poses, and the errors against
        // one target the closed-form IK checks its branches with.
        let fk8 = braco_kinematics::dh::Fk8::new(&chain);
        let target = chain.fk_unchecked(&q);
        g.bench_function("fk8/braco", |b| b.iter(|| black_box(fk8.poses(black_box(&q8)))));
        g.bench_function("fk8_errors/braco", |b| b.iter(|| black_box(fk8.errors(black_box(&q8), &target))));
        g.bench_function("jacobian/braco", |b| b.iter(|| chain.jacobian_into(black_box(&q), &mut jac)));
        g.bench_function("jacobian/k", |b| {
            b.iter(|| {
                kc.set_joint_positions_unchecked(black_box(&q));
                kc.update_transforms();
                black_box(k::jacobian(&kc))
            })
        });
        g.finish();
    }
    let arm = Chain::new(&Robot::builtin("arm_model").unwrap(), None).unwrap();
    let solver = ik::Geometric3Dof::new(&arm).unwrap();
    let target = ik::Target { position: arm.fk_unchecked(&[0.5, 0.3, -0.6]).translation.vector, orientation: None };
    let tol = ik::Tolerance::default();
    c.bench_function("arm_model_3dof/geometric_ik_nearest", |b| {
        b.iter(|| black_box(solver.solve_nearest(black_box(&target), &[0.0; 3], &tol)))
    });
    c.bench_function("arm_model_3dof/geometric_ik_all_branches", |b| {
        b.iter(|| black_box(solver.solve_all(black_box(&target), &[0.0; 3], &tol)))
    });
    // The UR5's closed form: the eight candidates alone, every branch wrapped and checked by
    // FK, and that ordered by the motion (what the IK node runs), against the numerical
    // solver's one solution on the same pose.
    let ur5 = Chain::new(&Robot::builtin("ur5").unwrap(), None).unwrap();
    let closed = braco_kinematics::ik6::Closed6::new(&ur5).unwrap();
    let q = [0.3, -1.1, 1.2, -0.4, 0.9, 0.2];
    let pose = ur5.fk_unchecked(&q);
    let from = [0.0, -1.0, 1.0, 0.0, 1.0, 0.0];
    c.bench_function("ur5_6dof/closed_form_candidates", |b| b.iter(|| black_box(closed.candidates(black_box(&pose), &from))));
    let opts = ik::NumericalOptions::default();
    c.bench_function("ur5_6dof/closed_form_all_branches_fk_checked", |b| {
        b.iter(|| black_box(closed.solve(black_box(&pose), &from, &opts.tolerance)))
    });
    let mut all = ik::Solver::Closed6(Box::new(closed.clone()));
    c.bench_function("ur5_6dof/closed_form_all_branches_fk_checked_ordered", |b| {
        b.iter(|| black_box(all.solve_all(black_box(&ik::Target::pose(&pose)), &from, &opts)))
    });
    let mut numerical = ik::Numerical::new(&ur5);
    c.bench_function("ur5_6dof/numerical_one_solution", |b| {
        b.iter(|| black_box(numerical.solve(black_box(&ik::Target::pose(&pose)), &from, &opts)))
    });
    // A spherical-wrist arm (the IRB 2400's lengths): braco's closed form against an
    // independent one, rs-opw-kinematics, both returning every branch checked by FK and
    // ordered nearest the current joints.
    use rs_opw_kinematics::kinematic_traits::Kinematics;
    let irb = opw::chain(opw::IRB2400, 2.0 * PI);
    let peer = opw::peer(opw::IRB2400);
    let q = [0.3, -0.4, 0.5, -0.4, 0.9, 0.2];
    let pose = irb.fk_unchecked(&q);
    let from = [0.0, -0.3, 0.4, 0.0, 1.0, 0.0];
    let mut braco = ik::Solver::for_chain(&irb);
    c.bench_function("irb2400_6dof/closed_form_all_branches_fk_checked_ordered/braco", |b| {
        b.iter(|| black_box(braco.solve_all(black_box(&ik::Target::pose(&pose)), &from, &opts)))
    });
    let theirs = opw::pose(&pose);
    c.bench_function("irb2400_6dof/closed_form_all_branches_fk_checked_ordered/rs_opw_kinematics", |b| {
        b.iter(|| black_box(peer.inverse_continuing(black_box(&theirs), &from)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
