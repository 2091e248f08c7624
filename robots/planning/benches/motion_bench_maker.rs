//! The 700 MotionBenchMaker Panda problems (Chamzas et al., "MotionBenchMaker: A Tool to
//! Generate and Benchmark Motion Planning Datasets", RA-L 2022; 7 sets × 100, as VAMP's
//! sdist ships them): braco's RRT-Connect + shortcutting on each, every path verified on the
//! exact geometry (the meshes, with parry) at 0.002 rad; per set: solved, median and p95 of
//! plan + shortcut time, the configurations checked, and the paths' joint-space length. Each path is verified on the
//! geometry of the description it was planned with (the meshes; VAMP's spheres), and the
//! count of those also free on the meshes is given (VAMP's spheres do not hold the meshes
//! everywhere: a path on them may graze a mesh).
//!
//!     taskset -c 0 cargo bench -p braco-planning --bench motion_bench_maker
//!     BRACO_MBM_SETS=cage BRACO_MBM_PROBLEMS=20 cargo bench -p braco-planning --bench motion_bench_maker
//!
//! Built for this machine's own instructions, as VAMP builds itself (`-march=native -mavx2`,
//! its `cmake/CompilerSettings.cmake`), in a target folder of its own (the flag rebuilds every
//! crate):
//!
//!     RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR=target/native taskset -c 1 cargo bench -p braco-planning --bench motion_bench_maker
//!
//! Two models of the arm, each reported: braco's automatic spheres from the description's own
//! collision meshes (`panda.urdf`), and VAMP's hand-made spheres (`panda_spherized.urdf`).
//! The problems come from `benches/fetch_mbm.sh` (downloaded, cached, never committed).
//! Single thread; the budget is iterations (the time a problem takes does not change its path).
//!
//! `BRACO_MBM_MODELS=panda_spherized.urdf` (or `panda.urdf`) runs one of the two models.
//!
//! `BRACO_MBM_REPEAT=N` plans each problem N times (the same seed, so the same path) and takes
//! the median of its times: less noise from a shared machine (5 is enough to tell two builds
//! apart by a few percent).
//!
//! `BRACO_MBM_PATHS=FILE` also writes every verified path of the first model, with the joints'
//! limits and braco's timed duration, one JSON object a line: what `benches/toppra_compare.sh`
//! times again with toppra.

use std::{
    path::{Path, PathBuf},
    sync::Arc,
    time::Instant,
};

use braco_planning::{timing, Checker, CollisionModel, ExactChecker, ModelOptions, PlanOptions, Planner, Scene, Srdf};
use braco_robot::Robot;
use serde_yaml_ng::Value;

const SETS: &[&str] = &["table_pick", "table_under_pick", "bookshelf_small", "bookshelf_tall", "bookshelf_thin", "box", "cage"];

/// rad: the exact check's step along a path.
const VERIFY_STEP: f64 = 0.002;

fn problems_dir() -> PathBuf {
    if let Ok(d) = std::env::var("BRACO_MBM") {
        return d.into();
    }
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/fetch_mbm.sh");
    let out = std::process::Command::new("sh").arg(&script).output().expect("sh runs benches/fetch_mbm.sh");
    assert!(out.status.success(), "{}: {}", script.display(), String::from_utf8_lossy(&out.stderr));
    PathBuf::from(String::from_utf8_lossy(&out.stdout).trim())
}

/// The chain-order joint values of a MoveIt `joint_state` (names and positions).
fn joints(state: &Value, names: &[String]) -> Vec<f64> {
    let n: Vec<&str> = state["name"].as_sequence().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    let p: Vec<f64> = state["position"].as_sequence().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    names.iter().map(|j| p[n.iter().position(|x| x == j).unwrap()]).collect()
}

fn goal(request: &Value, names: &[String]) -> Vec<f64> {
    let c = request["goal_constraints"][0]["joint_constraints"].as_sequence().unwrap();
    names.iter().map(|j| c.iter().find(|x| x["joint_name"].as_str() == Some(j)).unwrap()["position"].as_f64().unwrap()).collect()
}

struct Row {
    /// Solved and free on the model's own description's geometry.
    solved: usize,
    /// Of those, free on the meshes of panda.urdf too.
    on_meshes: usize,
    total: usize,
    wrong: usize,
    times: Vec<f64>,
    /// Configurations checked per solved problem.
    checks: Vec<f64>,
    /// Joint-space lengths of the paths, rad.
    lengths: Vec<f64>,
}

impl Row {
    /// One line of the table.
    fn print(&mut self, set: &str) {
        self.times.sort_by(f64::total_cmp);
        self.checks.sort_by(f64::total_cmp);
        self.lengths.sort_by(f64::total_cmp);
        println!(
            "{set:<18} {:>4}/{:<3} {:>8} {:>12.3} {:>12.3} {:>14.0} {:>15} {:>12.2}",
            self.solved,
            self.total,
            self.wrong,
            percentile(&self.times, 0.5),
            percentile(&self.times, 0.95),
            percentile(&self.checks, 0.5),
            self.on_meshes,
            percentile(&self.lengths, 0.5)
        );
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let dir = problems_dir();
    let per_set: usize = std::env::var("BRACO_MBM_PROBLEMS").ok().and_then(|s| s.parse().ok()).unwrap_or(100);
    let repeat: usize = std::env::var("BRACO_MBM_REPEAT").ok().and_then(|s| s.parse().ok()).unwrap_or(1).max(1);
    let mut paths_out = std::env::var("BRACO_MBM_PATHS").ok().map(|f| std::io::BufWriter::new(std::fs::File::create(f).unwrap()));
    let sets: Vec<String> = std::env::var("BRACO_MBM_SETS")
        .map(|s| s.split(',').map(str::to_string).collect())
        .unwrap_or_else(|_| SETS.iter().map(|s| s.to_string()).collect());
    // `BRACO_MBM_MODELS=panda_spherized.urdf` runs one model only.
    let models = std::env::var("BRACO_MBM_MODELS").unwrap_or_default();
    for (label, urdf) in
        [("automatic spheres (panda.urdf meshes)", "panda.urdf"), ("VAMP's spheres (panda_spherized.urdf)", "panda_spherized.urdf")]
    {
        if !models.is_empty() && !models.split(',').any(|m| m == urdf) {
            continue;
        }
        let robot = Robot::load(&dir.join(urdf).to_string_lossy()).unwrap_or_else(|e| panic!("{urdf}: {e}"));
        for w in &robot.warnings {
            eprintln!("{urdf}: {w}");
        }
        let srdf = Srdf::from_file(&dir.join("panda.srdf"), &robot).unwrap();
        let built = Instant::now();
        let model = Arc::new(CollisionModel::new(&robot, &ModelOptions { srdf: Some(srdf), ..ModelOptions::default() }).unwrap());
        let per_link: Vec<String> =
            model.bodies().iter().map(|b| format!("{} {}", b.link.trim_start_matches("panda_"), b.spheres.len())).collect();
        println!(
            "\n{label}: {} spheres ({}), built in {:.0} ms",
            model.spheres().len(),
            per_link.join(", "),
            built.elapsed().as_secs_f64() * 1e3
        );
        // How far the spheres reach out of the geometry they hold (0 for a description of spheres).
        let overhang: Vec<String> = model
            .bodies()
            .iter()
            .map(|b| {
                let mm = braco_planning::spheres::overhang(&b.shapes, &model.spheres()[b.spheres.clone()], 64) * 1e3;
                format!("{} {mm:.0}", b.link.trim_start_matches("panda_"))
            })
            .collect();
        println!("overhang, mm (the farthest a sphere's surface reaches out of its link): {}", overhang.join(", "));
        // Every path is also checked on the meshes.
        let mesh_robot = Robot::load(&dir.join("panda.urdf").to_string_lossy()).unwrap();
        let mesh_srdf = Srdf::from_file(&dir.join("panda.srdf"), &mesh_robot).unwrap();
        let mesh_model =
            Arc::new(CollisionModel::new(&mesh_robot, &ModelOptions { srdf: Some(mesh_srdf), ..ModelOptions::default() }).unwrap());
        assert!(!mesh_model.bodies().is_empty() && !model.bodies().is_empty(), "{urdf}: no collision geometry was read");
        let names = model.joint_names().to_vec();
        println!(
            "{:<18} {:>8} {:>8} {:>12} {:>12} {:>14} {:>15} {:>12}",
            "set", "solved", "wrong", "median ms", "p95 ms", "median checks", "free on meshes", "median rad"
        );
        let mut all = Row { solved: 0, on_meshes: 0, total: 0, wrong: 0, times: vec![], checks: vec![], lengths: vec![] };
        for set in &sets {
            let folder = dir.join("problems").join(format!("{set}_panda"));
            let mut row = Row { solved: 0, on_meshes: 0, total: 0, wrong: 0, times: vec![], checks: vec![], lengths: vec![] };
            for i in 1..=per_set {
                let request = folder.join(format!("request{i:04}.yaml"));
                let Ok(text) = std::fs::read_to_string(&request) else { continue };
                let req: Value = serde_yaml_ng::from_str(&text).unwrap();
                let scene = Scene::from_file(&folder.join(format!("scene{i:04}.yaml"))).unwrap();
                let start = joints(&req["start_state"]["joint_state"], &names);
                let goal = goal(&req, &names);
                let checker = Checker::new(model.clone(), &scene);
                let planner = Planner::new(&checker, PlanOptions { seed: i as u64, ..PlanOptions::default() });
                let began = Instant::now();
                let result = planner.plan(&start, &goal);
                let mut tries = vec![began.elapsed().as_secs_f64() * 1e3];
                for _ in 1..repeat {
                    let began = Instant::now();
                    std::hint::black_box(planner.plan(&start, &goal)).ok();
                    tries.push(began.elapsed().as_secs_f64() * 1e3);
                }
                tries.sort_by(f64::total_cmp);
                let took = percentile(&tries, 0.5);
                row.total += 1;
                match result {
                    Ok(plan) => {
                        let own = ExactChecker::new(model.clone(), &scene);
                        if let Some((_, c)) = own.path_contact(&plan.path, VERIFY_STEP) {
                            row.wrong += 1;
                            eprintln!("{set} {i}: the path collides on {urdf}'s own geometry: {c}");
                        } else {
                            row.solved += 1;
                            row.times.push(took);
                            row.checks.push(plan.checks as f64);
                            row.lengths.push(braco_planning::path_length(&plan.path));
                            if let (Some(out), "panda.urdf") = (paths_out.as_mut(), urdf) {
                                use std::io::Write;
                                let limits = timing::JointLimits::from_model(&model);
                                let timed = timing::time_path(&plan.path, &limits);
                                let line = serde_json::json!({
                                    "set": set, "problem": i, "path": plan.path,
                                    "velocity": limits.velocity, "acceleration": limits.acceleration,
                                    "braco_duration": timed.last().map_or(0.0, |p| p.time_from_start),
                                });
                                writeln!(out, "{line}").unwrap();
                            }
                            // On panda.urdf the check above was on the meshes already.
                            let meshes = ExactChecker::new(mesh_model.clone(), &scene);
                            let on_meshes = if urdf == "panda.urdf" { None } else { meshes.path_contact(&plan.path, VERIFY_STEP) };
                            match on_meshes {
                                None => row.on_meshes += 1,
                                Some((_, c)) => eprintln!("{set} {i}: free on {urdf}, but not on the meshes: {c}"),
                            }
                        }
                    }
                    Err(e) => eprintln!("{set} {i}: {e}"),
                }
            }
            row.print(set);
            all.solved += row.solved;
            all.total += row.total;
            all.wrong += row.wrong;
            all.on_meshes += row.on_meshes;
            all.times.extend(row.times);
            all.checks.extend(row.checks);
            all.lengths.extend(row.lengths);
        }
        all.print("all");
        // Only the first model's paths are written.
        if let Some(mut out) = paths_out.take() {
            use std::io::Write;
            out.flush().unwrap();
        }
    }
}
