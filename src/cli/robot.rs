//! `braco robot info|check|inertia`, `braco fk`, `braco ik`.

use std::path::PathBuf;

use braco_kinematics::{dh, ik, Chain};
use braco_robot::{mesh::TriMesh, Robot, SearchPath};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::json;

#[derive(clap::Subcommand)]
pub enum RobotCommand {
    /// Print a robot's link tree, joints (in chain order), DH table, masses and limits.
    ///
    /// Example: `braco robot info arm_model`
    Info(InfoArgs),
    /// Load and validate a URDF or xacro file; print every problem with its line and fix.
    ///
    /// Example: `braco robot check my_arm.urdf.xacro`
    Check {
        /// The .urdf or .xacro file.
        file: PathBuf,
    },
    /// Print the robot's URDF, xacro expanded (what `xacro FILE` prints in ROS).
    ///
    /// Example: `braco robot urdf arm_model > arm_model.urdf`
    Urdf {
        /// A built-in robot or a .urdf/.xacro file.
        robot: String,
    },
    /// Mass, centre of mass and inertia of a closed STL mesh at a density.
    ///
    /// Example: `braco robot inertia link.stl --density 2700 --scale 0.001`
    Inertia {
        /// The STL file.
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
pub struct InfoArgs {
    /// A built-in robot (arm_model, ur5, panda) or a .urdf/.xacro file.
    pub robot: String,
    /// The tip link of the chain (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
}

/// `braco fk ROBOT q1 … qn`: the tip pose for joint values.
#[derive(clap::Args)]
pub struct FkArgs {
    /// A built-in robot or a .urdf/.xacro file.
    pub robot: String,
    /// Joint values (rad or m), chain order (see `braco robot info`).
    #[arg(allow_negative_numbers = true)]
    pub q: Vec<f64>,
    /// The tip link (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `braco ik ROBOT x y z [qx qy qz qw]`: joint values that put the tip there.
#[derive(clap::Args)]
pub struct IkArgs {
    /// A built-in robot or a .urdf/.xacro file.
    pub robot: String,
    /// Position x y z (m), then optionally orientation qx qy qz qw.
    #[arg(allow_negative_numbers = true, num_args = 3..=7)]
    pub target: Vec<f64>,
    /// The tip link (default: the end effector).
    #[arg(long)]
    pub tip: Option<String>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(command: RobotCommand) -> anyhow::Result<()> {
    match command {
        RobotCommand::Info(a) => info(a),
        RobotCommand::Check { file } => {
            let robot = Robot::from_file(&file, &SearchPath::from_env())?.strict()?;
            println!(
                "{}: robot `{}` is valid: {} links, {} joints ({} movable), {:.3} kg",
                file.display(),
                robot.name,
                robot.links.len(),
                robot.joints.len(),
                robot.movable_joints().len(),
                robot.total_mass()
            );
            Ok(())
        }
        RobotCommand::Urdf { robot } => {
            print!("{}", Robot::load(&robot)?.urdf);
            Ok(())
        }
        RobotCommand::Inertia { mesh, density, scale } => {
            anyhow::ensure!(density > 0.0 && density.is_finite(), "--density must be positive (kg/m³)");
            let m = TriMesh::read_stl(&mesh, [scale; 3]).map_err(|e| anyhow::anyhow!("{}: {e}", mesh.display()))?;
            if let Err(e) = m.check_closed() {
                eprintln!("warning: {}: {e}; the mass properties are not meaningful", mesh.display());
            }
            let p = m.mass_properties(density);
            let i = p.inertia;
            println!("<!-- {}: {} triangles, volume {:.6e} m³, density {density} kg/m³ -->", mesh.display(), m.triangles.len(), p.volume);
            println!("<inertial>");
            println!("  <origin xyz=\"{:.6} {:.6} {:.6}\" rpy=\"0 0 0\"/>", p.center_of_mass.x, p.center_of_mass.y, p.center_of_mass.z);
            println!("  <mass value=\"{:.6}\"/>", p.mass);
            println!(
                "  <inertia ixx=\"{:.6e}\" ixy=\"{:.6e}\" ixz=\"{:.6e}\" iyy=\"{:.6e}\" iyz=\"{:.6e}\" izz=\"{:.6e}\"/>",
                i[(0, 0)], i[(0, 1)], i[(0, 2)], i[(1, 1)], i[(1, 2)], i[(2, 2)]
            );
            println!("</inertial>");
            Ok(())
        }
    }
}

fn info(args: InfoArgs) -> anyhow::Result<()> {
    let robot = Robot::load(&args.robot)?;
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
    println!("\njoints, chain order (root → {}):", chain.tip_name());
    println!("  {:<22} {:>10} {:>10} {:>10} {:>10}", "name", "lower", "upper", "effort", "velocity");
    for j in chain.joints() {
        let jj = robot.joint(&j.name).map_err(anyhow::Error::msg)?;
        println!("  {:<22} {:>10.4} {:>10.4} {:>10.2} {:>10.3}", j.name, j.lower, j.upper, jj.limits.effort, jj.limits.velocity);
    }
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

pub fn fk(args: FkArgs) -> anyhow::Result<()> {
    let robot = Robot::load(&args.robot)?;
    let chain = Chain::new(&robot, args.tip.as_deref())?;
    let pose = chain.fk(&args.q)?;
    let out = pose_json(chain.tip_name(), &pose);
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

pub fn ik(args: IkArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.target.len() == 3 || args.target.len() == 7, "give x y z, or x y z qx qy qz qw ({} numbers given)", args.target.len());
    let robot = Robot::load(&args.robot)?;
    let chain = Chain::new(&robot, args.tip.as_deref())?;
    let t = &args.target;
    let orientation = (t.len() == 7).then(|| UnitQuaternion::from_quaternion(Quaternion::new(t[6], t[3], t[4], t[5])));
    let target = ik::Target { position: Vector3::new(t[0], t[1], t[2]), orientation };
    let seed = chain.mid_limits();
    let (solver, solutions) = match ik::Geometric3Dof::new(&chain) {
        Ok(g) if orientation.is_none() => ("geometric", g.solve_all(&target, &seed, &ik::Tolerance::default())?),
        _ => {
            let mut n = ik::Numerical::new(&chain);
            ("numerical", vec![n.solve(&target, &seed, &ik::NumericalOptions { timeout: None, ..Default::default() })?])
        }
    };
    if args.json {
        println!(
            "{}",
            json!({
                "solver": solver,
                "joints": chain.joint_names(),
                "solutions": solutions.iter().map(|s| s.q.clone()).collect::<Vec<_>>(),
                "branches": solutions.iter().map(|s| s.branch).collect::<Vec<_>>(),
                "position_error": solutions.iter().map(|s| s.position_error).collect::<Vec<_>>(),
            })
        );
    } else {
        println!("{} solution(s) ({solver}), joints {}; each checked by FK:", solutions.len(), chain.joint_names().join(", "));
        for s in &solutions {
            let q: Vec<String> = s.q.iter().map(|v| format!("{v:.6}")).collect();
            println!("  [{}]  {}  error {:.1e} m", q.join(", "), s.branch.unwrap_or(""), s.position_error);
        }
    }
    Ok(())
}
