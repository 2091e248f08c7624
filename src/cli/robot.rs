//! `braco robot info|check|inertia`, `braco fk`, `braco ik`.

use std::path::PathBuf;

use braco_kinematics::{dh, ik, Chain};
use braco_robot::{mesh::TriMesh, Geometry, Robot, SearchPath, Stops};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::json;

#[derive(clap::Subcommand)]
pub(super) enum RobotCommand {
    /// Print a robot's link tree, joints (in chain order), DH table, masses and limits.
    ///
    /// Example: `braco robot info arm_model`
    Info(InfoArgs),
    /// Load and check a URDF or xacro file: every problem with its line and fix, then a
    /// summary (joints, chain and tip, meshes, whether the simulator accepts it).
    ///
    /// Warnings (an open mesh, an identified inertia that needs balancing) do not fail the
    /// check; `--strict` makes them errors (a teacher checking a student's URDF).
    ///
    /// Example: `braco robot check my_arm.urdf.xacro hand:=false --strict`
    Check {
        /// The .urdf or .xacro file.
        file: PathBuf,
        /// xacro arguments, `NAME:=VALUE`, as ROS takes them.
        args: Vec<String>,
        /// Warnings and what stops the simulator are errors too.
        #[arg(long)]
        strict: bool,
    },
    /// Print the robot's URDF, xacro expanded (what `xacro FILE` prints in ROS).
    ///
    /// Example: `braco robot urdf arm_model > arm_model.urdf`
    Urdf {
        /// A built-in robot or a .urdf/.xacro file.
        robot: String,
        /// xacro arguments, `NAME:=VALUE`.
        args: Vec<String>,
    },
    /// Mass, centre of mass and inertia of a closed mesh (STL, COLLADA or OBJ) at a density.
    ///
    /// Example: `braco robot inertia link.stl --density 2700 --scale 0.001`
    Inertia {
        /// The mesh file.
        mesh: PathBuf,
        /// kg/m³ (aluminium 2700, steel 7850, PLA 1240).
        #[arg(long)]
        density: f64,
        /// Mesh units to metres (0.001 for a mesh in millimetres).
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
    },
}

#[derive(clap::Args)]
pub(super) struct InfoArgs {
    /// A built-in robot (arm_model, ur5, panda) or a .urdf/.xacro file.
    pub robot: String,
    /// xacro arguments, `NAME:=VALUE`.
    pub args: Vec<String>,
    /// The tip link of the chain (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
}

/// `braco fk ROBOT q1 … qn`: the tip pose for joint values.
#[derive(clap::Args)]
pub(super) struct FkArgs {
    /// A built-in robot or a .urdf/.xacro file.
    pub robot: String,
    /// Joint values (rad or m), chain order (see `braco robot info`), and any xacro
    /// arguments as `NAME:=VALUE`.
    #[arg(allow_negative_numbers = true)]
    pub q: Vec<String>,
    /// The tip link (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
    /// Print each joint's DH transform and their running product, standard and modified
    /// conventions, to compare with a derivation by hand.
    #[arg(long)]
    pub steps: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `braco ik ROBOT x y z [qx qy qz qw]`: joint values that put the tip there.
#[derive(clap::Args)]
pub(super) struct IkArgs {
    /// A built-in robot or a .urdf/.xacro file.
    pub robot: String,
    /// Position x y z (m), then optionally orientation qx qy qz qw; xacro arguments as
    /// `NAME:=VALUE`.
    #[arg(allow_negative_numbers = true, num_args = 3..)]
    pub target: Vec<String>,
    /// The tip link (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
    /// Where the arm is now, rad (comma-separated, chain order): solutions are wrapped to
    /// the angles nearest it and ordered by the motion from it (default: mid-range).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub from: Option<Vec<f64>>,
    /// Print every branch with its motion from --from (default: the nearest one).
    #[arg(long)]
    pub all: bool,
    /// Print JSON (every branch).
    #[arg(long)]
    pub json: bool,
}

/// xacro arguments: `(NAME, VALUE)` pairs.
pub(super) type XacroArgs = Vec<(String, String)>;

/// Splits `NAME:=VALUE` xacro arguments (as ROS's command lines take them) from the other
/// words; a `:=` with no name is an error.
pub(super) fn split_xacro_args(words: &[String]) -> anyhow::Result<(Vec<String>, XacroArgs)> {
    let mut rest = Vec::new();
    let mut args = Vec::new();
    for w in words {
        match w.split_once(":=") {
            Some(("", _)) => anyhow::bail!("`{w}`: a xacro argument is NAME:=VALUE"),
            Some((k, v)) => args.push((k.to_string(), v.to_string())),
            None => rest.push(w.clone()),
        }
    }
    Ok((rest, args))
}

/// Numbers from the command line, each named in the error when it is not one.
pub(super) fn numbers(words: &[String], what: &str) -> anyhow::Result<Vec<f64>> {
    words
        .iter()
        .map(|w| w.parse::<f64>().map_err(|_| anyhow::anyhow!("{what}: `{w}` is not a number (xacro arguments are NAME:=VALUE)")))
        .collect()
}

/// A robot from the command line: a name or path, and xacro arguments.
pub(super) fn load(robot: &str, args: &[(String, String)]) -> anyhow::Result<Robot> {
    Ok(Robot::load_with_args(robot, args)?)
}

pub(super) fn run(command: RobotCommand) -> anyhow::Result<()> {
    match command {
        RobotCommand::Info(a) => info(a),
        RobotCommand::Check { file, args, strict } => check(&file, &args, strict),
        RobotCommand::Urdf { robot, args } => {
            let (_, args) = split_xacro_args(&args)?;
            print!("{}", load(&robot, &args)?.urdf);
            Ok(())
        }
        RobotCommand::Inertia { mesh, density, scale } => {
            anyhow::ensure!(density > 0.0 && density.is_finite(), "--density must be positive (kg/m³)");
            let m = TriMesh::read(&mesh, [scale; 3]).map_err(|e| anyhow::anyhow!("{}: {e}", mesh.display()))?.mesh;
            if let Err(e) = m.check_closed() {
                anyhow::bail!(
                    "{}: {e}: a mesh with holes bounds no solid, so it has no mass properties; close it in your CAD tool (no holes)",
                    mesh.display()
                );
            }
            let p = m.mass_properties(density);
            let i = p.inertia;
            println!("<!-- {}: {} triangles, volume {:.6e} m³, density {density} kg/m³ -->", mesh.display(), m.triangles.len(), p.volume);
            println!("<inertial>");
            println!("  <origin xyz=\"{:.6} {:.6} {:.6}\" rpy=\"0 0 0\"/>", p.center_of_mass.x, p.center_of_mass.y, p.center_of_mass.z);
            println!("  <mass value=\"{:.6}\"/>", p.mass);
            println!(
                "  <inertia ixx=\"{:.6e}\" ixy=\"{:.6e}\" ixz=\"{:.6e}\" iyy=\"{:.6e}\" iyz=\"{:.6e}\" izz=\"{:.6e}\"/>",
                i[(0, 0)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 1)],
                i[(1, 2)],
                i[(2, 2)]
            );
            println!("</inertial>");
            Ok(())
        }
    }
}

/// `braco robot check`: the problems, then the summary.
fn check(file: &std::path::Path, words: &[String], strict: bool) -> anyhow::Result<()> {
    let (rest, args) = split_xacro_args(words)?;
    anyhow::ensure!(rest.is_empty(), "`{}`: give xacro arguments as NAME:=VALUE", rest.join(" "));
    let started = std::time::Instant::now();
    let robot = Robot::from_file_with_args(file, &SearchPath::from_env(), &args)?;
    let elapsed = started.elapsed();
    for w in &robot.warnings {
        let kind = if w.stops == Stops::Simulation { "error (simulator)" } else { "warning" };
        println!("{kind}: {}: {w}", file.display());
    }
    let movable = robot.movable_joints();
    let mimics = robot.mimic_joints();
    println!(
        "{}: robot `{}`: {} links, {} joints ({} movable, {} mimic), {:.3} kg, loaded in {:.0} ms",
        file.display(),
        robot.name,
        robot.links.len(),
        robot.joints.len(),
        movable.len(),
        mimics.len(),
        robot.total_mass(),
        elapsed.as_secs_f64() * 1e3
    );
    match Chain::new(&robot, None) {
        Ok(chain) => {
            println!("  chain: {} → {} ({} joints: {})", chain.root_name(), chain.tip_name(), chain.dof(), chain.joint_names().join(", "))
        }
        Err(e) => println!("  chain: none to the default tip ({e})"),
    }
    let others: Vec<String> = robot.tip_candidates().iter().skip(1).map(|(l, dof)| format!("{} ({dof})", robot.links[*l].name)).collect();
    if !others.is_empty() {
        println!("  other tips (--tip): {}", others.join(", "));
    }
    let lumped: Vec<String> = robot.lumped_links().iter().map(|(link, into)| format!("{link} → {into}")).collect();
    if !lumped.is_empty() {
        println!("  lumped into their parents for the simulator (fixed joints, as Gazebo does): {}", lumped.join(", "));
    }
    match super::controllers::builtin_controllers(&robot.name)? {
        Some(c) => println!("  controllers: built in, {} ({} controllers)", c.source, c.controllers.len()),
        None => println!(
            "  controllers: a launch with no controller file gives each of the {} movable joint(s) a position controller on the \
             simulator's position interface (and joint_states at 50 Hz)",
            movable.len()
        ),
    }
    let mut formats = std::collections::BTreeMap::new();
    let mut files = std::collections::BTreeSet::new();
    for shape in robot.links.iter().flat_map(|l| l.visuals.iter().chain(&l.collisions)) {
        if let Geometry::Mesh { path, format, .. } = &shape.geometry {
            if files.insert(path.clone()) {
                *formats.entry(format.as_str()).or_insert(0) += 1;
            }
        }
    }
    let bytes: u64 = files.iter().filter_map(|p| std::fs::metadata(p).ok()).map(|m| m.len()).sum();
    let formats: Vec<String> = formats.iter().map(|(f, n)| format!("{n} {f}")).collect();
    println!("  meshes: {} ({:.1} MB)", if formats.is_empty() { "none".to_string() } else { formats.join(", ") }, bytes as f64 / 1e6);
    if !robot.ros2_control.is_empty() {
        for b in &robot.ros2_control {
            let joints: Vec<String> = b.joints.iter().map(|j| format!("{} [{}]", j.name, j.command_interfaces.join(","))).collect();
            println!("  ros2_control `{}` ({}): {}", b.name, b.plugin.as_deref().unwrap_or("no plugin"), joints.join(", "));
        }
    }
    let warnings = robot.warnings.iter().filter(|w| w.stops == Stops::Nothing).count();
    println!("  warnings: {warnings}");
    let sim = braco_sim::Sim::new(&robot, braco_sim::SimConfig::default());
    match &sim {
        Ok(_) => println!("  simulator: accepts it"),
        Err(e) => println!("  simulator: refuses it: {e}"),
    }
    if strict {
        let n = robot.warnings.len() + usize::from(sim.is_err());
        anyhow::ensure!(n == 0, "{}: {n} problem(s) with --strict (listed above)", file.display());
    }
    Ok(())
}

fn info(args: InfoArgs) -> anyhow::Result<()> {
    let (_, xargs) = split_xacro_args(&args.args)?;
    let robot = load(&args.robot, &xargs)?;
    println!("robot {} ({}), {:.3} kg", robot.name, robot.source.display(), robot.total_mass());
    println!("\nlink tree:");
    fn walk(robot: &Robot, link: usize, depth: usize) {
        let l = &robot.links[link];
        let mass = l.inertial.as_ref().map_or("massless".to_string(), |i| format!("{} kg", i.mass));
        println!("{}{} ({mass})", "  ".repeat(depth + 1), l.name);
        for &j in &l.child_joints {
            let joint = &robot.joints[j];
            println!("{}└ {} [{}]", "  ".repeat(depth + 1), joint.name, joint.kind.as_str());
            walk(robot, joint.child, depth + 1);
        }
    }
    walk(&robot, robot.root, 0);
    let chain = Chain::new(&robot, args.tip.as_deref())?;
    let tips: Vec<String> = robot.tip_candidates().iter().map(|(l, dof)| format!("{} ({dof} joints)", robot.links[*l].name)).collect();
    println!("\ntip candidates (the first is the default; --tip LINK picks another): {}", tips.join(", "));
    for j in robot.mimic_joints() {
        let (leader, m, o) = robot.mimic_leader(j);
        println!("mimic: {} = {m} · {} + {o}", robot.joints[j].name, robot.joints[leader].name);
    }
    println!("\njoints, chain order (root → {}):", chain.tip_name());
    println!("  {:<22} {:>10} {:>10} {:>10} {:>10}", "name", "lower", "upper", "effort", "velocity");
    for j in chain.joints() {
        let jj = robot.joint(&j.name)?;
        println!("  {:<22} {:>10.4} {:>10.4} {:>10.2} {:>10.3}", j.name, j.lower, j.upper, jj.limits.effort, jj.limits.velocity);
    }
    println!("\ninverse kinematics: {}", ik::Solver::for_chain(&chain).describe());
    for table in [dh::standard(&chain), dh::modified(&chain)] {
        println!("\nDH table ({:?}; m, rad):", table.convention);
        let (a, al) = if table.convention == dh::Convention::Standard { ("a", "alpha") } else { ("a(i-1)", "alpha(i-1)") };
        println!("  {:<22} {:>10} {:>10} {:>10} {:>10}", "joint", a, al, "d", "theta");
        for r in &table.rows {
            println!("  {:<22} {:>10.5} {:>10.5} {:>10.5} {:>10.5}", r.joint, r.a, r.alpha, r.d, r.theta);
        }
        let b = table.base.translation.vector;
        let t = table.tool.translation.vector;
        println!("  base offset ({:.4}, {:.4}, {:.4}) m, tool offset ({:.4}, {:.4}, {:.4}) m", b.x, b.y, b.z, t.x, t.y, t.z);
    }
    if !robot.transmissions.is_empty() {
        println!("\ntransmissions:");
        for t in &robot.transmissions {
            println!("  {} → {} ({}, reduction {})", t.name, t.joint, t.hardware_interface, t.mechanical_reduction);
        }
    }
    if let Some(g) = &robot.gazebo_ros_control {
        println!("\ngazebo_ros_control: robotNamespace = {}", g.robot_namespace.as_deref().unwrap_or("(none)"));
    }
    Ok(())
}

fn pose_json(link: &str, iso: &nalgebra::Isometry3<f64>) -> serde_json::Value {
    let p = iso.translation.vector;
    let q = iso.rotation.coords; // [x, y, z, w]
    json!({"link": link, "position": [p.x, p.y, p.z], "orientation": [q.x, q.y, q.z, q.w]})
}

pub(super) fn fk(args: FkArgs) -> anyhow::Result<()> {
    let (q, xargs) = split_xacro_args(&args.q)?;
    let q = numbers(&q, "joint values")?;
    let robot = load(&args.robot, &xargs)?;
    let chain = Chain::new(&robot, args.tip.as_deref())?;
    let pose = chain.fk(&q)?;
    let out = pose_json(chain.tip_name(), &pose);
    if args.steps {
        return print_steps(&chain, &q, args.json);
    }
    if args.json {
        println!("{out}");
    } else {
        let p = pose.translation.vector;
        let (r, pi, y) = pose.rotation.euler_angles();
        println!("{} in {}: position ({:.6}, {:.6}, {:.6}) m", chain.tip_name(), chain.root_name(), p.x, p.y, p.z);
        let q = pose.rotation.coords;
        println!("  orientation [x y z w] = [{:.6}, {:.6}, {:.6}, {:.6}], rpy = ({r:.6}, {pi:.6}, {y:.6}) rad", q.x, q.y, q.z, q.w);
    }
    Ok(())
}

/// A 4x4 homogeneous matrix, one row per line, indented.
fn matrix_lines(t: &nalgebra::Isometry3<f64>, indent: &str) -> String {
    let m = t.to_homogeneous();
    (0..4)
        .map(|i| format!("{indent}[{}]", (0..4).map(|j| format!("{:>10.6}", m[(i, j)])).collect::<Vec<_>>().join(" ")))
        .collect::<Vec<_>>()
        .join("\n")
}

fn matrix_json(t: &nalgebra::Isometry3<f64>) -> serde_json::Value {
    let m = t.to_homogeneous();
    json!((0..4).map(|i| (0..4).map(|j| m[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>())
}

/// `braco fk ROBOT q... --steps`: the DH derivation, both conventions.
fn print_steps(chain: &Chain, q: &[f64], as_json: bool) -> anyhow::Result<()> {
    let tables = [dh::standard(chain), dh::modified(chain)];
    if as_json {
        let v: Vec<serde_json::Value> = tables
            .iter()
            .map(|t| {
                let steps: Vec<serde_json::Value> = t
                    .steps(q)
                    .iter()
                    .zip(&t.rows)
                    .zip(q)
                    .map(|((s, r), v)| json!({ "joint": r.joint, "q": v, "a": r.a, "alpha": r.alpha, "d": r.d, "theta": r.theta, "transform": matrix_json(&s.transform), "running": matrix_json(&s.running) }))
                    .collect();
                json!({ "convention": format!("{:?}", t.convention).to_lowercase(), "base": matrix_json(&t.base), "steps": steps, "tool": matrix_json(&t.tool), "tip": matrix_json(&t.fk(q)) })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    for t in &tables {
        let (name, formula) = match t.convention {
            dh::Convention::Standard => ("standard (distal)", "A_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)"),
            dh::Convention::Modified => ("modified (Craig)", "A_i = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i + q_i) Tz(d_i)"),
        };
        println!("DH, {name}: {formula}; m, rad");
        println!("  base (the root to frame 0):\n{}", matrix_lines(&t.base, "    "));
        for (i, ((s, r), v)) in t.steps(q).iter().zip(&t.rows).zip(q).enumerate() {
            println!(
                "  A_{} `{}`: q = {v:.6}, a = {:.6}, alpha = {:.6}, d = {:.6}, theta = {:.6}",
                i + 1,
                r.joint,
                r.a,
                r.alpha,
                r.d,
                r.theta
            );
            println!("{}", matrix_lines(&s.transform, "    "));
            println!("  base * A_1 ... A_{}:\n{}", i + 1, matrix_lines(&s.running, "    "));
        }
        println!("  tool (frame {} to `{}`):\n{}", t.rows.len(), chain.tip_name(), matrix_lines(&t.tool, "    "));
        let p = t.fk(q).translation.vector;
        println!("  tip = base * A_1 ... A_{} * tool: position ({:.6}, {:.6}, {:.6}) m\n", t.rows.len(), p.x, p.y, p.z);
    }
    let p = chain.fk_unchecked(q).translation.vector;
    println!("braco's FK (from the URDF): position ({:.6}, {:.6}, {:.6}) m", p.x, p.y, p.z);
    Ok(())
}

pub(super) fn ik(args: IkArgs) -> anyhow::Result<()> {
    let (target, xargs) = split_xacro_args(&args.target)?;
    let t = &numbers(&target, "target")?;
    anyhow::ensure!(t.len() == 3 || t.len() == 7, "give x y z, or x y z qx qy qz qw ({} numbers given)", t.len());
    let robot = load(&args.robot, &xargs)?;
    let chain = Chain::new(&robot, args.tip.as_deref())?;
    let orientation = (t.len() == 7).then(|| UnitQuaternion::from_quaternion(Quaternion::new(t[6], t[3], t[4], t[5])));
    let target = ik::Target { position: Vector3::new(t[0], t[1], t[2]), orientation };
    let from = match args.from {
        Some(q) => {
            chain.check(&q).map_err(|e| anyhow::anyhow!("--from: {e}"))?;
            q
        }
        None => chain.mid_limits(),
    };
    let mut solver = ik::Solver::for_chain(&chain);
    let solutions = solver.solve_all(&target, &from, &ik::NumericalOptions::default())?;
    if args.json {
        println!(
            "{}",
            json!({
                "solver": solver.name(),
                "family": solver.describe(),
                "joints": chain.joint_names(),
                "from": from,
                "solutions": solutions.iter().map(|s| s.q.to_vec()).collect::<Vec<_>>(),
                "branches": solutions.iter().map(|s| s.branch).collect::<Vec<_>>(),
                "motion": solutions.iter().map(|s| s.motion).collect::<Vec<_>>(),
                "singular": solutions.iter().map(|s| s.singular).collect::<Vec<_>>(),
                "position_error": solutions.iter().map(|s| s.position_error).collect::<Vec<_>>(),
            })
        );
        return Ok(());
    }
    let fmt = |q: &[f64]| q.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(", ");
    let shown = if args.all { &solutions[..] } else { &solutions[..1] };
    println!(
        "{} solution(s), {}; joints {}; each checked by FK, nearest motion from [{}] first:",
        solutions.len(),
        solver.describe(),
        chain.joint_names().join(", "),
        fmt(&from)
    );
    for s in shown {
        let largest = s.q.iter().zip(&from).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        println!(
            "  [{}]  {}  motion {:.3} (largest joint move {largest:.3} rad)  error {:.1e} m{}",
            fmt(&s.q),
            s.branch.unwrap_or(""),
            s.motion,
            s.position_error,
            s.singular.map(|w| format!("  singular: {w}")).unwrap_or_default()
        );
    }
    if !args.all && solutions.len() > 1 {
        println!("  … and {} more: --all lists every branch", solutions.len() - 1);
    }
    Ok(())
}
