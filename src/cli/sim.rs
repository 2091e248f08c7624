//! `braco sim run`: simulate without Zenoh and write a CSV, for spreadsheets and numpy.

use std::{io::Write, path::PathBuf};

use braco_robot::Robot;
use braco_sim::{Sim, SimConfig};

#[derive(clap::Subcommand)]
pub(super) enum SimCommand {
    /// Simulate a robot headless (zero or constant efforts) and write one CSV row per step.
    ///
    /// Columns: `time`, each joint's position (rad or m), then `<joint>.vel` for each
    /// joint (rad/s or m/s).
    ///
    /// Example: `braco sim run arm_model --duration 2 --init 0,0.5,0.5 --csv swing.csv`
    Run(RunArgs),
}

#[derive(clap::Args)]
pub(super) struct RunArgs {
    /// A built-in robot or a .urdf/.xacro file.
    pub robot: String,
    /// xacro arguments, `NAME:=VALUE`.
    pub args: Vec<String>,
    /// Simulated seconds.
    #[arg(long, default_value_t = 1.0)]
    pub duration: f64,
    /// Initial joint positions, comma-separated, in `braco robot info` joint order.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub init: Vec<f64>,
    /// Constant efforts (N·m or N), comma-separated, same order.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub effort: Vec<f64>,
    /// Physics step, s.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Write the CSV here (default: standard output).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// No ground plane.
    #[arg(long)]
    pub no_ground: bool,
}

pub(super) fn run(command: SimCommand) -> anyhow::Result<()> {
    let SimCommand::Run(a) = command;
    anyhow::ensure!(a.dt > 0.0 && a.dt.is_finite() && a.dt <= 0.1, "--dt must be in (0, 0.1] s, got {}", a.dt);
    anyhow::ensure!(a.duration >= 0.0 && a.duration.is_finite(), "--duration must be a non-negative number of seconds");
    let (rest, xargs) = super::robot::split_xacro_args(&a.args)?;
    anyhow::ensure!(rest.is_empty(), "`{}`: give xacro arguments as NAME:=VALUE", rest.join(" "));
    let robot = Robot::load_with_args(&a.robot, &xargs)?;
    let n = robot.movable_joints().len();
    let names = robot.movable_joint_names().join(", ");
    anyhow::ensure!(a.init.len() <= n, "--init has {} values; {} has {n} joints ({names})", a.init.len(), robot.name);
    anyhow::ensure!(
        a.effort.is_empty() || a.effort.len() == n,
        "--effort has {} values; {} has {n} joints ({names})",
        a.effort.len(),
        robot.name
    );
    let config = SimConfig { dt: a.dt, ground: !a.no_ground, ..SimConfig::default() };
    let mut sim = Sim::with_positions(&robot, config, &a.init)?;
    if !a.effort.is_empty() {
        sim.set_all_efforts(&a.effort)?;
    }
    let mut out: Box<dyn Write> = match &a.csv {
        Some(p) => {
            Box::new(std::io::BufWriter::new(std::fs::File::create(p).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?))
        }
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    let joints = sim.joint_names();
    let header: Vec<String> =
        std::iter::once("time".to_string()).chain(joints.iter().cloned()).chain(joints.iter().map(|j| format!("{j}.vel"))).collect();
    writeln!(out, "{}", header.join(","))?;
    let steps = (a.duration / a.dt).round() as u64;
    let row = |sim: &Sim, out: &mut Box<dyn Write>| -> std::io::Result<()> {
        let mut line = format!("{:?}", sim.time());
        for v in sim.positions().iter().chain(sim.velocities().iter()) {
            line.push_str(&format!(",{v:?}"));
        }
        writeln!(out, "{line}")
    };
    row(&sim, &mut out)?;
    let started = std::time::Instant::now();
    for _ in 0..steps {
        sim.step();
        row(&sim, &mut out)?;
    }
    out.flush()?;
    if let Some(p) = &a.csv {
        let wall = started.elapsed().as_secs_f64();
        eprintln!(
            "{steps} steps ({} s simulated) in {wall:.3} s: {:.0}× real time; wrote {}",
            a.duration,
            a.duration / wall.max(1e-9),
            p.display()
        );
    }
    Ok(())
}
