//! Step time and real-time factor of the built-in arms, headless, with MuJoCo (PyPI `mujoco`,
//! which loads URDF itself) on the same URDF and dt in the same run, and the largest joint
//! deviation between the two over a 1 s unactuated swing from the same state.
//!
//!     cargo bench -p braco-sim --bench step_vs_mujoco
//!
//! MuJoCo runs from `$BRACO_PYTHON` (default `.venv/bin/python`, then `python3`); without
//! it, only braco's numbers are printed. MuJoCo's time is its own C loop (`mujoco.rollout`),
//! no Python in it. `ratio` is the median of five rounds' braco / MuJoCo Euler.
//!
//! `BRACO_SWING_CSV=DIR` also writes each arm's three swings (braco, MuJoCo RK4, MuJoCo
//! Euler) to `DIR/<arm>_swing.csv`; `benches/plot_swing.py` draws them.

use std::{process::Command, time::Instant};

use braco_robot::Robot;
use braco_sim::{Sim, SimConfig};

fn python() -> Option<String> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let candidates = [std::env::var("BRACO_PYTHON").ok(), Some(format!("{root}/.venv/bin/python")), Some("python3".into())];
    candidates.into_iter().flatten().find(|p| Command::new(p).args(["-c", "import mujoco"]).output().is_ok_and(|o| o.status.success()))
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let py = python();
    let dt = 1e-3;
    let steps = 1000;
    println!(
        "{:<10} {:>10} {:>8} {:>16} {:>14} {:>8} {:>14} {:>14} {:>16}",
        "robot", "braco µs", "RTF", "MuJoCo Euler µs", "MuJoCo RK4 µs", "ratio", "max|Δq| 0.5 s", "max|Δq| 1 s", "Euler vs RK4 1 s"
    );
    // arm_model and the UR5 swing inside their joint limits for the whole second. The Panda
    // has no rest pose inside its limits: unactuated, it falls onto joint 2's upper limit
    // (1.7628 rad) within the second from any start, and the two simulators stop a joint at a
    // limit differently. Measured (2026-12): at 50 ms braco and MuJoCo agree within 2e-4 rad
    // on the UR5; at 1 s rapier with dt 1e-3 and 1 solver iteration is 0.07 rad from its own
    // dt → 0 limit (4 iterations: 0.017; dt 1e-4: 6.6e-3). Up to 0.78 s the UR5 deviates from
    // MuJoCo's RK4 less than MuJoCo's own Euler does (7.1e-2 against 9.2e-2 rad); then its wrist
    // reaches the 2π limit, which rapier holds and MuJoCo's soft limit (solref 0.02 s) lets it
    // pass by 0.33 rad, and the runs part (docs/benchmarks.md, with a plot).
    for (name, q0) in [
        ("arm_model", vec![0.0, 0.15, 0.1]),
        ("ur5", vec![0.0, -1.2, 0.8, -0.5, 0.3, 0.0]),
        ("panda", vec![0.0, 0.3, 0.0, -1.8, 0.0, 1.9, 0.7]),
    ] {
        let robot = Robot::builtin(name).unwrap();
        let config = SimConfig { dt, ground: false, solver_iterations: 1, ..SimConfig::default() };
        let urdf = std::env::temp_dir().join(format!("braco-bench-{name}.urdf"));
        std::fs::write(&urdf, &robot.urdf).unwrap();
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/mujoco_swing.py");
        let q: Vec<String> = q0.iter().map(|v| v.to_string()).collect();
        // The machine is shared and noisy: five rounds, each 1000 braco steps then a MuJoCo
        // run, and the medians of the times and of the per-round ratios.
        let (mut ours, mut euler, mut rk4, mut ratio) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut traj = Vec::new();
        let (mut dev, mut dev_half, mut dev_euler) = (f64::NAN, f64::NAN, f64::NAN);
        for round in 0..5 {
            let mut sim = Sim::with_positions(&robot, config.clone(), &q0).unwrap();
            let t = Instant::now();
            for _ in 0..steps {
                sim.step();
            }
            let us = t.elapsed().as_secs_f64() / steps as f64 * 1e6;
            ours.push(us);
            if round == 0 {
                // The swing, recorded apart from the timed runs.
                let mut sim = Sim::with_positions(&robot, config.clone(), &q0).unwrap();
                traj.push(sim.positions());
                for _ in 0..steps {
                    sim.step();
                    traj.push(sim.positions());
                }
            }
            let Some(py) = &py else { continue };
            let out = Command::new(py)
                .args([script, urdf.to_str().unwrap(), &dt.to_string(), &steps.to_string(), &q.join(",")])
                .output()
                .unwrap();
            if !out.status.success() {
                eprintln!("mujoco failed on {name}: {}", String::from_utf8_lossy(&out.stderr));
                continue;
            }
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let e = v["us_per_step_euler"].as_f64().unwrap();
            euler.push(e);
            rk4.push(v["us_per_step_rk4"].as_f64().unwrap());
            ratio.push(us / e);
            if round == 0 {
                let theirs: Vec<Vec<f64>> = serde_json::from_value(v["trajectory"].clone()).unwrap();
                let euler_traj: Vec<Vec<f64>> = serde_json::from_value(v["trajectory_euler"].clone()).unwrap();
                let max_dev = |a: &[Vec<f64>], b: &[Vec<f64>], n: usize| {
                    a.iter().zip(b).take(n).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max)
                };
                dev = max_dev(&traj, &theirs, steps + 1);
                dev_half = max_dev(&traj, &theirs, steps / 2 + 1);
                // How far MuJoCo's own Euler is from its RK4: what a first-order step costs.
                dev_euler = max_dev(&euler_traj, &theirs, steps + 1);
                if let Ok(dir) = std::env::var("BRACO_SWING_CSV") {
                    write_swing(
                        &format!("{dir}/{name}_swing.csv"),
                        dt,
                        &[("braco", &traj), ("mujoco_rk4", &theirs), ("mujoco_euler", &euler_traj)],
                    );
                }
            }
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let (ours, euler, rk4, ratio) = (median(&mut ours), median(&mut euler), median(&mut rk4), median(&mut ratio));
        let rtf = dt * 1e6 / ours;
        println!(
            "{name:<10} {ours:>10.2} {rtf:>7.0}× {euler:>16.2} {rk4:>14.2} {ratio:>7.2}× {dev_half:>14.2e} {dev:>14.2e} {dev_euler:>16.2e}"
        );
    }
    if py.is_none() {
        println!("(MuJoCo not found: `pip install mujoco` in .venv, or set BRACO_PYTHON)");
    }
}

/// The three swings side by side, one row per step: `time,braco_q1,…,mujoco_rk4_q1,…`
/// (rad; `nodes/sim/benches/plot_swing.py` draws them).
fn write_swing(path: &str, dt: f64, runs: &[(&str, &Vec<Vec<f64>>)]) {
    let dof = runs[0].1[0].len();
    let mut out = String::from("time");
    for (run, _) in runs {
        for k in 1..=dof {
            out += &format!(",{run}_q{k}");
        }
    }
    out.push('\n');
    for i in 0..runs.iter().map(|(_, t)| t.len()).min().unwrap_or(0) {
        out += &format!("{}", i as f64 * dt);
        for (_, t) in runs {
            for v in t[i].iter().take(dof) {
                out += &format!(",{v}");
            }
        }
        out.push('\n');
    }
    match std::fs::write(path, out) {
        Ok(()) => println!("  wrote {path}"),
        Err(e) => eprintln!("cannot write {path}: {e}"),
    }
}
