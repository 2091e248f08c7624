//! `braco grade fk|ik|jacobian|trajectory|planning`: checks a student's node against braco's
//! kinematics, trajectories or plans;
//! `braco grade pid GAINS.yaml --spec …`: the PID lab, a student's gains judged on the
//! simulated arm's step responses.
//!
//! With a command after `--`, the grader runs the arm itself (simulator in lockstep and the
//! robot's controllers, in this process, on a loopback-only Zenoh network) and the command
//! as the node under test; without one, it grades the node and arm already running at
//! `--namespace`. With `--class DIR` it grades every student of a classroom at once, keeps
//! the run in the class's history, and `braco grade report DIR` draws that history.

use std::{path::PathBuf, sync::Mutex};

use braco_assignment::{
    class,
    grader::{self, Options},
    judge::Tolerance,
    report::{Graded, Report},
    Kind,
};
use braco_kinematics::Chain;
use braco_msgs::classroom;
use braco_robot::Robot;
use braco_runtime::Namespace;
use tokio::io::AsyncBufReadExt;

use super::ConnectArgs;

/// What `braco grade` judges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum GradeKind {
    /// A student's FK node.
    Fk,
    /// A student's IK node.
    Ik,
    /// A student's Jacobian node: `P/jacobian/compute`, and resolved rate on `P/velocity/goal`.
    Jacobian,
    /// A student's trajectory node: `P/trajectory/compute` (cubic, quintic, trapezoidal).
    Trajectory,
    /// A student's planner: `P/planner/plan`, around a box, checked on the exact geometry.
    Planning,
    /// A student's PID gains (the PID lab): GAINS.yaml, in the ROS controller YAML.
    Pid,
    /// What the class learned: the page of every `--class` run in DIR (DIR/report.html, .csv).
    Report,
}

#[derive(clap::Args)]
pub(super) struct GradeArgs {
    /// `fk`, `ik` or `jacobian`: which node is graded; `pid`: the gains in GAINS.yaml; `report`: the
    /// class's history in DIR.
    pub kind: GradeKind,
    /// For `pid`: the student's controller YAML (the layout of config/arm_model_control.yaml:
    /// a position controller per joint with its `pid: {p, i, d}`). For `report`: the
    /// classroom folder.
    #[arg(value_name = "GAINS.yaml|DIR")]
    pub file: Option<PathBuf>,
    /// For `pid`: what each joint's step response must achieve, e.g.
    /// `overshoot=5%,settling=0.5s,error=0.01` (also `rise=0.2s`; error in rad, or m).
    #[arg(long)]
    pub spec: Option<String>,
    /// For `pid`: rad (or m), the step each joint is given, from where the arm rests.
    #[arg(long, default_value_t = 0.5)]
    pub step: f64,
    /// The node under test, to start (after `--`): `-- python my_fk/fk_node.py`. The grader
    /// then runs the arm itself, faster than real time.
    #[arg(last = true)]
    pub command: Vec<String>,
    /// A built-in robot or a .urdf/.xacro file: the arm the node drives.
    #[arg(long, default_value = "arm_model")]
    pub robot: String,
    /// The robot's namespace (default: its name).
    #[arg(long)]
    pub namespace: Option<String>,
    /// For `trajectory`: the arm's controller file, with a JointTrajectoryController of the
    /// chain's joints that carries the student's trajectories out (default for arm_model:
    /// config/arm_model_trajectory.yaml, built in). With `--class`: the file the students'
    /// arms run, whose trajectory controller the classroom's rules let the teacher command
    /// only if it is named `arm_controller`.
    #[arg(long, value_name = "FILE.yaml")]
    pub controllers: Option<PathBuf>,
    /// How many cases.
    #[arg(long, default_value_t = 20)]
    pub cases: usize,
    /// The same seed gives the same cases.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// s each case may take (wall-clock).
    #[arg(long, default_value_t = 15.0)]
    pub timeout: f64,
    /// %: below this score the exit code is 1.
    #[arg(long, default_value_t = 80.0)]
    pub passing: f64,
    /// Write JUnit XML here (classroom autograders read it).
    #[arg(long, value_name = "FILE.xml")]
    pub junit: Option<PathBuf>,
    /// Print the report as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// A classroom folder (`braco classroom init --out DIR`): grade every student's
    /// `lab/<student>/<robot>` through the router with the teacher's credentials, and print
    /// a gradebook (also written to DIR/grades-<kind>.csv).
    #[arg(long, value_name = "DIR")]
    pub class: Option<PathBuf>,
    #[command(flatten)]
    pub connect: ConnectArgs,
}

impl GradeArgs {
    /// The node graded (`fk`, `ik`); none for the PID lab.
    pub(super) fn node_kind(&self) -> Option<Kind> {
        match self.kind {
            GradeKind::Fk => Some(Kind::Fk),
            GradeKind::Ik => Some(Kind::Ik),
            GradeKind::Jacobian => Some(Kind::Jacobian),
            GradeKind::Trajectory => Some(Kind::Trajectory),
            GradeKind::Planning => Some(Kind::Planning),
            GradeKind::Pid | GradeKind::Report => None,
        }
    }
}

pub(super) async fn run(a: GradeArgs) -> anyhow::Result<()> {
    anyhow::ensure!(a.cases > 0, "--cases must be at least 1");
    anyhow::ensure!(a.timeout > 0.0, "--timeout must be positive (s)");
    let Some(kind) = a.node_kind() else {
        anyhow::bail!("`braco grade pid` grades gains, not a node (cli::grade_pid)");
    };
    let robot = Robot::load(&a.robot)?;
    anyhow::ensure!(
        a.file.is_none() && a.spec.is_none(),
        "a gains file and --spec are for `braco grade pid`; `braco grade {}` grades a node",
        kind.as_str()
    );
    let chain = Chain::new(&robot, None)?;
    let namespace = a.namespace.clone().unwrap_or_else(|| robot.name.clone());
    // The Jacobian grader puts the arm at each line's start through these.
    let controllers =
        super::controllers::builtin_controllers(&robot.name)?.and_then(|c| super::controllers::motion_controllers(&chain, Some(&c)));
    let controllers = controllers.unwrap_or_default();
    let trajectory = match kind {
        Kind::Trajectory => Some(trajectory_controllers(&a, &robot.name, &chain)?),
        _ => None,
    };
    let collision_model = match kind {
        Kind::Planning => Some(std::sync::Arc::new(
            braco_planning::CollisionModel::new(&robot, &braco_planning::ModelOptions::default())
                .map_err(|e| anyhow::anyhow!("{}: the collision model: {e}", robot.name))?,
        )),
        _ => None,
    };
    if let Some(dir) = &a.class {
        if let Some(t) = &trajectory {
            anyhow::ensure!(
                t.name == classroom::GRADED_TRAJECTORY_CONTROLLER,
                "{}: the trajectory controller is `{}`, and a classroom's rules let the teacher command only each student's `{}`: name it so in the file the students launch with",
                t.file.display(),
                t.name,
                classroom::GRADED_TRAJECTORY_CONTROLLER
            );
        }
        let work = ClassWork {
            kind,
            chain: &chain,
            robot: &robot.name,
            controllers: &controllers,
            trajectory: trajectory.as_ref(),
            collision_model,
        };
        return class(&a, &work, dir).await;
    }
    let options = Options {
        trajectory_controller: trajectory.as_ref().map(|t| t.name.clone()),
        collision_model,
        ..options(&a, kind, Namespace::new(&namespace)?, &robot.name, &controllers)
    };
    let report = if a.command.is_empty() {
        let session = a.connect.open().await?;
        let r = grader::grade(&session, &chain, &options, &|| None, &|g| progress(&a, g)).await;
        braco_runtime::close(&session).await;
        r?
    } else {
        with_own_arm(&a, &chain, &options, trajectory.as_ref()).await?
    };
    finish(&a, &report)
}

fn options(a: &GradeArgs, kind: Kind, namespace: Namespace, robot: &str, controllers: &[String]) -> Options {
    Options {
        kind,
        namespace,
        robot: robot.to_string(),
        cases: a.cases,
        seed: a.seed,
        timeout: a.timeout,
        startup: if a.command.is_empty() { 10.0 } else { 60.0 },
        passing: a.passing,
        give_up_after: 3,
        results_under: None,
        tolerance: Tolerance::default(),
        controllers: controllers.to_vec(),
        trajectory_controller: None,
        collision_model: None,
        // A student's arm in real time, across a router, hears commands later than the
        // grader's own in lockstep.
        lead: if a.command.is_empty() { 3.0 } else { 0.2 },
    }
}

/// A controller file with a trajectory controller of the chain's joints.
struct TrajectoryControllers {
    /// The file, as the grader's own arm loads it.
    file: PathBuf,
    /// The controller.
    name: String,
    /// A copy of a built-in file, removed with this.
    _copy: Option<tempfile_guard::Removed>,
}

/// The arm's trajectory controller file: `--controllers`, else the robot's built-in one.
fn trajectory_controllers(a: &GradeArgs, robot: &str, chain: &Chain) -> anyhow::Result<TrajectoryControllers> {
    let (file, text, copy) = match &a.controllers {
        Some(f) => (f.clone(), std::fs::read_to_string(f).map_err(|e| anyhow::anyhow!("--controllers {}: {e}", f.display()))?, None),
        None => {
            let (name, text) = super::controllers::builtin_trajectory_controllers(robot).ok_or_else(|| {
                anyhow::anyhow!(
                    "braco grade trajectory carries the trajectories out with a JointTrajectoryController: give the arm's controller file with one (--controllers FILE.yaml); `{robot}` has none built in"
                )
            })?;
            // The grader's own arm reads a file: the built-in one, copied where it can.
            let path = std::env::temp_dir().join(format!("braco-grade-{}-{}", std::process::id(), name.replace('/', "-")));
            std::fs::write(&path, text).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
            (path.clone(), text.to_string(), Some(tempfile_guard::Removed(path)))
        }
    };
    let config = braco_control::config::ControllerConfig::from_str(&text, &file.display().to_string())?;
    let name = super::controllers::trajectory_controller_of(chain, &config).ok_or_else(|| {
        anyhow::anyhow!(
            "{}: no JointTrajectoryController drives every joint of the chain ({})",
            file.display(),
            chain.joint_names().join(", ")
        )
    })?;
    Ok(TrajectoryControllers { file, name, _copy: copy })
}

/// A file removed when this drops.
mod tempfile_guard {
    pub(super) struct Removed(pub(super) std::path::PathBuf);

    impl Drop for Removed {
        fn drop(&mut self) {
            if let Err(e) = std::fs::remove_file(&self.0) {
                tracing::debug!("{}: {e}", self.0.display());
            }
        }
    }
}

/// A class's case line: the student's name in front, since every student is graded at once.
fn progress_of(a: &GradeArgs, student: &str, g: &Graded) {
    if !a.json {
        eprint!("  {student:<12}");
        progress(a, g);
    }
}

fn progress(a: &GradeArgs, g: &Graded) {
    if a.json {
        return;
    }
    let mark = if g.passed { "ok  " } else { "FAIL" };
    let first = g.findings.first().map(|f| format!(": {}", f.problem.label())).unwrap_or_default();
    eprintln!("  {mark} {:<16} {:>5.2} s{first}", g.case.id, g.time);
}

fn finish(a: &GradeArgs, report: &Report) -> anyhow::Result<()> {
    if let Some(f) = &a.junit {
        std::fs::write(f, report.junit()).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", f.display()))?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(report)?);
    } else {
        print!("{}", report.table());
        if let Some(f) = &a.junit {
            println!("JUnit XML: {}", f.display());
        }
    }
    if !report.passed() {
        std::process::exit(1);
    }
    Ok(())
}

/// The arm in this process, the node under test as a child on a loopback-only network.
/// `trajectory`: the controller file the arm runs (trajectories), else the robot's own.
async fn with_own_arm(
    a: &GradeArgs,
    chain: &Chain,
    options: &Options,
    trajectory: Option<&TrajectoryControllers>,
) -> anyhow::Result<Report> {
    let endpoint = super::connect::free_loopback_endpoint()?;
    let arm_net = ConnectArgs { listen: vec![endpoint.clone()], no_multicast: true, ..Default::default() };
    let grader_net = ConnectArgs { connect: vec![endpoint.clone()], no_multicast: true, ..Default::default() };
    let ns = options.namespace.clone();
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let robot = a.robot.clone();
    // The Jacobian and planning assignments keep braco's kinematics node: the grader puts the
    // arm at each line's start with it (`fk/goal`), and a student's planner checks collisions
    // with it (`collision/check`), as on a student's own launch.
    let kinematics = matches!(options.kind, Kind::Jacobian | Kind::Planning);
    // A planning case never moves the arm.
    let paused = options.kind == Kind::Planning;
    // Trajectories are carried out by the file's trajectory controller.
    let file = trajectory.map(|t| t.file.clone());
    let arm = super::launch::GraderArm { controllers: file, kinematics, paused };
    let arm = super::launch::spawn_grader_arm(robot, ns, arm_net, arm, stopped);
    let session = grader_net.open().await?;

    let mut cmd = tokio::process::Command::new(&a.command[0]);
    cmd.args(&a.command[1..])
        .env("BRACO_NAMESPACE", options.namespace.as_str())
        .env("BRACO_CONNECT", &endpoint)
        .env("BRACO_MODE", "peer")
        .env("BRACO_NO_MULTICAST", "1")
        .env_remove("BRACO_ZENOH_CONFIG")
        .env_remove("ZENOH_CONFIG")
        .env_remove("BRACO_LISTEN")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .kill_on_drop(true);
    super::supervise::die_with_parent(&mut cmd);
    let mut child = cmd.spawn().map_err(|e| anyhow::anyhow!("cannot start `{}`: {e}", a.command.join(" ")))?;
    if !a.json {
        eprintln!("grading `{}` (pid {}) on {}", a.command.join(" "), child.id().unwrap_or(0), options.namespace);
    }
    // The node's output, prefixed, on stderr: the table stays readable on stdout.
    for pipe in [
        child.stdout.take().map(|o| Box::new(o) as Box<dyn tokio::io::AsyncRead + Unpin + Send>),
        child.stderr.take().map(|e| Box::new(e) as _),
    ]
    .into_iter()
    .flatten()
    {
        tokio::spawn(async move {
            let mut lines = tokio::io::BufReader::new(pipe).lines();
            while let Ok(Some(l)) = lines.next_line().await {
                eprintln!("  [node] {l}");
            }
        });
    }
    // The child and, once it has ended, how: the grader asks between cases.
    let state = Mutex::new((child, None::<String>));
    let check = || -> Option<String> {
        let mut s = state.lock().ok()?;
        let (child, exited) = &mut *s;
        if exited.is_none() {
            if let Ok(Some(status)) = child.try_wait() {
                *exited = Some(format!("it {}", super::supervise::describe(status)));
            }
        }
        exited.clone()
    };
    let result = grader::grade(&session, chain, options, &check, &|g| progress(a, g)).await;

    let (mut child, _) = state.into_inner().map_err(|_| anyhow::anyhow!("the node's state was poisoned by a panic"))?;
    if matches!(child.try_wait(), Ok(None)) {
        super::supervise::stop_child(&mut child, "the node under test").await;
    }
    braco_runtime::close(&session).await;
    stop_arm(stop, arm).await;
    Ok(result?)
}

/// Stops the arm a grader ran in its own process, saying how it ended if not well. The arm
/// ends with the stop; if it ended already, so much the better.
pub(super) async fn stop_arm(stop: tokio::sync::oneshot::Sender<()>, arm: tokio::task::JoinHandle<anyhow::Result<()>>) {
    stop.send(()).unwrap_or(());
    match arm.await {
        Ok(Err(e)) => eprintln!("the grader's arm stopped with an error: {e}"),
        Err(e) => eprintln!("the grader's arm stopped with a panic: {e}"),
        Ok(Ok(())) => {}
    }
}

/// One student's line of the gradebook.
struct Row {
    student: String,
    report: Result<Report, String>,
    time: f64,
}

/// What a class is graded on: the same for every student.
struct ClassWork<'a> {
    kind: Kind,
    chain: &'a Chain,
    robot: &'a str,
    /// Each chain joint's position controller (the Jacobian grader).
    controllers: &'a [String],
    /// The trajectory controller that carries the trajectories out (the trajectory grader).
    trajectory: Option<&'a TrajectoryControllers>,
    /// The arm's collision model (the planning grader).
    collision_model: Option<std::sync::Arc<braco_planning::CollisionModel>>,
}

async fn class(a: &GradeArgs, g: &ClassWork<'_>, dir: &std::path::Path) -> anyhow::Result<()> {
    let (kind, robot) = (g.kind, g.robot);
    let students = super::classroom::students_of(dir)?;
    let mut connect = a.connect.clone();
    if connect.config.is_none() {
        connect.config = Some(dir.join("teacher.json5"));
    }
    let session = connect.open().await?;
    let ns_tail = a.namespace.clone().unwrap_or_else(|| robot.to_string());
    // Every student at once: each grading waits on its own student's arm, so the class takes
    // about as long as its slowest student rather than the sum of them.
    let mut gradings = Vec::new();
    for s in &students {
        let space = classroom::student(s)?;
        let ns = Namespace::new(&ns_tail)?.prefixed(space.as_str())?;
        // Results anywhere in the student's own space: the router lets a student's node
        // hear only of subscribers inside it, so a wider key would hear nothing at all.
        let options = Options {
            results_under: Some(space),
            trajectory_controller: g.trajectory.map(|t| t.name.clone()),
            collision_model: g.collision_model.clone(),
            ..options(a, kind, ns.clone(), robot, g.controllers)
        };
        eprintln!("grading {s} ({ns})");
        let (session, chain) = (&session, g.chain);
        gradings.push(async move {
            let began = std::time::Instant::now();
            let r = grader::grade(session, chain, &options, &|| None, &|g| progress_of(a, s, g)).await.map_err(|e| e.to_string());
            if let Err(e) = &r {
                eprintln!("  {s}: {e}");
            }
            Row { student: s.clone(), report: r, time: began.elapsed().as_secs_f64() }
        });
    }
    let began = std::time::Instant::now();
    let rows = futures::future::join_all(gradings).await;
    let class_time = began.elapsed().as_secs_f64();
    braco_runtime::close(&session).await;
    let csv = gradebook_csv(&rows);
    let file = dir.join(format!("grades-{}.csv", kind.as_str()));
    std::fs::write(&file, &csv).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", file.display()))?;
    let run = class::Run {
        time: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64()),
        kind: kind.as_str().into(),
        robot: robot.into(),
        cases: a.cases,
        seed: a.seed,
        students: rows.iter().map(|r| class::StudentRun::new(&r.student, r.report.as_ref().map_err(String::as_str))).collect(),
    };
    let history = class::append(dir, &run)?;
    if a.json {
        let v: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| match &r.report {
                Ok(rep) => serde_json::json!({ "student": r.student, "score": rep.score(), "report": rep, "time": r.time }),
                Err(e) => serde_json::json!({ "student": r.student, "score": 0.0, "error": e, "time": r.time }),
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("gradebook: braco grade {} on {robot}, {} cases each (seed {})", kind.as_str(), a.cases, a.seed);
        println!("  {:<16} {:>6}  {:>7}  failures by category", "student", "score", "time");
        for r in &rows {
            let (score, failures) = match &r.report {
                Ok(rep) => (format!("{:.0} %", rep.score()), failures_by_category(rep)),
                Err(e) => ("0 %".to_string(), e.clone()),
            };
            println!("  {:<16} {score:>6}  {:>5.1} s  {failures}", r.student, r.time);
        }
        println!("the class in {class_time:.1} s (every student at once); CSV: {}", file.display());
        println!("history: {} (`braco grade report {}` draws what the class learned)", history.display(), dir.display());
    }
    Ok(())
}

/// `braco grade report DIR`: the page of the class's history.
pub(super) fn report(a: &GradeArgs) -> anyhow::Result<()> {
    let dir =
        a.file.as_deref().or(a.class.as_deref()).ok_or_else(|| anyhow::anyhow!("give the classroom folder: braco grade report DIR"))?;
    let runs = class::read(dir)?;
    let name = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let name = name.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
    let (page, table) = (dir.join("report.html"), dir.join("report.csv"));
    std::fs::write(&page, class::html(&runs, &name)).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", page.display()))?;
    std::fs::write(&table, class::csv(&runs)).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", table.display()))?;
    println!("{} runs: {} and {}", runs.len(), page.display(), table.display());
    Ok(())
}

fn failures_by_category(r: &Report) -> String {
    let failed = r.by_category().into_iter().map(|(c, cs)| (c, cs.iter().filter(|g| !g.passed).count()));
    failed.filter(|(_, n)| *n > 0).map(|(c, n)| format!("{} {n}", c.as_str())).collect::<Vec<_>>().join(", ")
}

fn gradebook_csv(rows: &[Row]) -> String {
    let mut s = String::from("student,score,cases,passed,failures,time_s,error\n");
    let q = braco_assignment::class::csv_field;
    for r in rows {
        match &r.report {
            Ok(rep) => s.push_str(&format!(
                "{},{:.1},{},{},{},{:.1},\n",
                r.student,
                rep.score(),
                rep.cases.len(),
                rep.cases.iter().filter(|c| c.passed).count(),
                q(&failures_by_category(rep)),
                r.time
            )),
            Err(e) => s.push_str(&format!("{},0.0,0,0,,{:.1},{}\n", r.student, r.time, q(e))),
        }
    }
    s
}
