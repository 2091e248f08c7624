//! `braco plan`: a collision-free path around a scene's obstacles, verified, then timed.

use std::{collections::HashMap, path::PathBuf, sync::Arc, time::Duration};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::json;

use braco_kinematics::ik::Target;
use braco_planning::{goals, timing, Checker, CollisionModel, ExactChecker, ModelOptions, PlanOptions, Planner, Scene, Srdf};

use super::robot::{load, numbers, split_xacro_args};

/// rad: the joint-space step at which a plan is verified on the exact geometry.
pub(crate) const VERIFY_STEP: f64 = 0.002;

/// `braco plan ROBOT [NAME:=VALUE…] --scene FILE --from … (--to … | --to-pose x y z [q])`.
#[derive(clap::Args)]
pub(super) struct PlanArgs {
    /// A built-in robot or a .urdf/.xacro file, then any xacro arguments as `NAME:=VALUE`.
    #[arg(num_args = 1..)]
    pub robot: Vec<String>,
    /// The obstacles: braco's scene YAML or MoveIt's PlanningScene YAML (default: the floor only).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The start, rad (comma-separated, chain order, as `braco robot info` lists the joints).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
    pub from: Vec<f64>,
    /// The goal, rad (comma-separated, chain order).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, conflicts_with = "to_pose", required_unless_present = "to_pose")]
    pub to: Option<Vec<f64>>,
    /// The goal as a tip position x y z (m), optionally with an orientation qx qy qz qw: every
    /// IK branch that reaches it is tried, the ones in collision passed over, nearest first.
    #[arg(long, num_args = 3..=7, allow_negative_numbers = true)]
    pub to_pose: Option<Vec<f64>>,
    /// The tip link (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
    /// An SRDF whose `disable_collisions` say which link pairs are not checked (default: the
    /// adjacent ones and the pairs that never touch in 10 000 random configurations).
    #[arg(long)]
    pub srdf: Option<PathBuf>,
    /// MoveIt's `joint_limits.yaml`: velocity and acceleration limits for the timing (default:
    /// the URDF's velocities and 1 rad/s²).
    #[arg(long)]
    pub joint_limits: Option<PathBuf>,
    /// Joints that are not planned, held at a value: `NAME=VALUE,…` (a gripper's fingers).
    #[arg(long, value_delimiter = ',')]
    pub hold: Vec<String>,
    /// The seed: the same seed, scene and request give the same path.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The search's budget, in iterations.
    #[arg(long, default_value_t = PlanOptions::default().max_iterations)]
    pub max_iterations: usize,
    /// Ends the search after this many seconds, reported as such (default: only the budget).
    #[arg(long)]
    pub time_limit: Option<f64>,
    /// Print JSON: `path` (the waypoints) and `trajectory` (positions, velocities,
    /// time_from_start).
    #[arg(long)]
    pub json: bool,
}

pub(super) fn plan(args: PlanArgs) -> anyhow::Result<()> {
    let (words, xargs) = split_xacro_args(&args.robot)?;
    let [robot_name] = words.as_slice() else {
        anyhow::bail!("give one robot (then xacro arguments as NAME:=VALUE); got: {}", words.join(" "))
    };
    let robot = load(robot_name, &xargs)?;
    let mut fixed = HashMap::new();
    for h in &args.hold {
        let (name, value) = h.split_once('=').ok_or_else(|| anyhow::anyhow!("--hold `{h}`: write NAME=VALUE"))?;
        let value = numbers(&[value.to_string()], &format!("--hold {name}"))?[0];
        fixed.insert(name.to_string(), value);
    }
    let srdf = args.srdf.as_deref().map(|p| Srdf::from_file(p, &robot)).transpose()?;
    let options = ModelOptions { tip: args.tip.clone(), fixed, srdf, ..ModelOptions::default() };
    let model = Arc::new(CollisionModel::new(&robot, &options)?);
    let scene = match &args.scene {
        Some(path) => Scene::from_file(path)?,
        None => Scene::default(),
    };
    let checker = Checker::new(model.clone(), &scene);
    let names = model.joint_names().to_vec();
    let start = args.from;
    let (goal, branch) = match (&args.to, &args.to_pose) {
        (Some(q), _) => (q.clone(), None),
        (None, Some(t)) => {
            anyhow::ensure!(t.len() == 3 || t.len() == 7, "--to-pose: give x y z, or x y z qx qy qz qw ({} numbers given)", t.len());
            anyhow::ensure!(
                start.len() == model.dof(),
                "--from has {} values; the planned joints are {}: {}",
                start.len(),
                model.dof(),
                names.join(", ")
            );
            let orientation = (t.len() == 7).then(|| UnitQuaternion::from_quaternion(Quaternion::new(t[6], t[3], t[4], t[5])));
            let target = Target { position: Vector3::new(t[0], t[1], t[2]), orientation };
            let free = goals::free_goals(&checker, &target, &start)?;
            (free[0].q.to_vec(), free[0].branch)
        }
        (None, None) => unreachable!("clap requires --to or --to-pose"),
    };
    let plan_options = PlanOptions {
        seed: args.seed,
        max_iterations: args.max_iterations,
        time_limit: args.time_limit.map(Duration::from_secs_f64),
        ..PlanOptions::default()
    };
    let began = std::time::Instant::now();
    let plan = Planner::new(&checker, plan_options).plan(&start, &goal)?;
    let planned_in = began.elapsed();
    // Never a wrong path: the exact geometry, ten times finer than a 0.02 rad check.
    if let Some((q, contact)) = ExactChecker::new(model.clone(), &scene).path_contact(&plan.path, VERIFY_STEP) {
        anyhow::bail!(
            "the path found collides on the exact geometry at [{}]: {contact}; this is a bug in braco's sphere model, please report it with the scene",
            q.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ")
        );
    }
    let mut limits = timing::JointLimits::from_model(&model);
    if let Some(path) = &args.joint_limits {
        limits = limits.with_file(path, &names)?;
    }
    let trajectory = timing::time_path(&plan.path, &limits);
    let duration = trajectory.last().map_or(0.0, |p| p.time_from_start);
    if args.json {
        let points: Vec<_> = trajectory
            .iter()
            .map(|p| json!({"positions": p.positions, "velocities": p.velocities, "time_from_start": p.time_from_start}))
            .collect();
        println!(
            "{}",
            json!({
                "robot": robot.name,
                "joints": names,
                "path": plan.path,
                "trajectory": {"joint_names": names, "points": points},
                "found_waypoints": plan.found_waypoints,
                "iterations": plan.iterations,
                "checks": plan.checks,
                "goal_branch": branch,
                "verified_step": VERIFY_STEP,
                "duration": duration,
                "planning_time": planned_in.as_secs_f64(),
            })
        );
        return Ok(());
    }
    let fmt = |q: &[f64]| q.iter().map(|v| format!("{v:8.4}")).collect::<Vec<_>>().join(" ");
    println!(
        "{} waypoints ({} before shortcutting), {} iterations, {} configurations checked, {:.1} ms; free on the exact geometry at every {VERIFY_STEP} rad; {duration:.2} s at the joints' limits",
        plan.path.len(),
        plan.found_waypoints,
        plan.iterations,
        plan.checks,
        planned_in.as_secs_f64() * 1e3
    );
    if let Some(b) = branch {
        println!("goal: IK branch {b}");
    }
    println!("joints: {}", names.join(", "));
    for (i, q) in plan.path.iter().enumerate() {
        println!("{i:3}  {}", fmt(q));
    }
    Ok(())
}

/// The kinematics node's parameters: where its scene comes from.
#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct KinematicsParams {
    /// A scene file (braco's or MoveIt's YAML), relative to the launch file; default: the floor only.
    scene: Option<PathBuf>,
    /// An SRDF whose `disable_collisions` say which link pairs are not checked.
    srdf: Option<PathBuf>,
}

/// The scene the kinematics node serves and its goals avoid: its `scene` (and `srdf`)
/// parameters, else the floor alone.
pub(super) fn world(
    robot: &braco_robot::Robot,
    params: Option<&serde_yaml_ng::Value>,
    name: &str,
    origin: &str,
    base: &std::path::Path,
) -> anyhow::Result<Arc<braco_motion::World>> {
    let p: KinematicsParams = match params {
        Some(v) => serde_yaml_ng::from_value(v.clone()).map_err(|e| anyhow::anyhow!("{origin}: node `{name}` (kinematics) params: {e}"))?,
        None => KinematicsParams::default(),
    };
    let at = |p: &PathBuf| if p.is_relative() { base.join(p) } else { p.clone() };
    let srdf = p.srdf.as_ref().map(|f| Srdf::from_file(&at(f), robot)).transpose()?;
    let scene = match &p.scene {
        Some(f) => Scene::from_file(&at(f))?,
        None => Scene::default(),
    };
    let model = Arc::new(CollisionModel::new(robot, &ModelOptions { srdf, ..ModelOptions::default() })?);
    Ok(braco_motion::World::new(model, scene))
}
