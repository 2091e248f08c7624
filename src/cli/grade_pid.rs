//! `braco grade pid GAINS.yaml --spec overshoot=5%,settling=0.5s,error=0.01`: the PID lab.
//!
//! The arm runs in this process with the student's controllers (simulator in lockstep: the
//! same gains give the same figures on any machine, at any load), on a loopback-only network.
//! Each position controller in turn gets a step from where its joint rests; the controller
//! manager's `P/<controller>/step_response` is judged against the specification
//! (`braco_assignment::pid`).
//!
//! `--class DIR` grades every student's `DIR/pid/<student>.yaml` in turn, writes
//! `DIR/grades-pid.csv` and adds the run to the class's history (what `braco grade report`
//! draws), a figure of the specification standing for a category.

use std::time::Duration;

use anyhow::Context;
use braco_assignment::class;
use braco_assignment::pid::{self, JointStep, PidReport, Spec};
use braco_control::config::ControllerConfig;
use braco_msgs::{topics, Float64, JointState, StepResponse};
use braco_robot::{JointKind, Robot};
use braco_runtime::{Namespace, Publisher, Queue, Subscriber};

use super::{grade::GradeArgs, ConnectArgs};

/// s of wall-clock time for the arm to start and for each step's report (a step's window is 10 s
/// of simulated time, which lockstep runs faster than real time).
const WAIT: Duration = Duration::from_secs(120);

pub(super) async fn run(a: &GradeArgs) -> anyhow::Result<()> {
    let robot = &Robot::load(&a.robot)?;
    let spec: Spec =
        a.spec.as_deref().context("`braco grade pid` needs --spec, e.g. --spec overshoot=5%,settling=0.5s,error=0.01")?.parse()?;
    anyhow::ensure!(a.step.is_finite() && a.step > 0.0, "--step must be a positive number (rad, or m for a prismatic joint)");
    if let Some(dir) = &a.class {
        anyhow::ensure!(a.file.is_none(), "with --class, each student's gains are DIR/{PID_FOLDER}/<student>.yaml: give no GAINS.yaml");
        return class(a, robot, &spec, dir).await;
    }
    let gains = a
        .file
        .as_deref()
        .context("`braco grade pid` needs the gains: braco grade pid GAINS.yaml --spec overshoot=5%,settling=0.5s,error=0.01")?;
    let report = grade_gains(a, robot, gains, &spec).await?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.table());
    }
    if !report.passed() {
        std::process::exit(1);
    }
    Ok(())
}

/// Where `--class DIR` takes each student's gains: `DIR/pid/<student>.yaml`.
const PID_FOLDER: &str = "pid";

/// `braco grade pid --class DIR --spec …`: every student's gains, one after another (each
/// runs the arm in this process), into the class's history and `DIR/grades-pid.csv`.
async fn class(a: &GradeArgs, robot: &Robot, spec: &Spec, dir: &std::path::Path) -> anyhow::Result<()> {
    let students = super::classroom::students_of(dir)?;
    let folder = dir.join(PID_FOLDER);
    let began = std::time::Instant::now();
    let mut rows: Vec<(String, Result<PidReport, String>)> = Vec::new();
    for s in &students {
        let file = folder.join(format!("{s}.yaml"));
        eprintln!("grading {s} ({})", file.display());
        let r = if file.is_file() {
            grade_gains(a, robot, &file, spec).await.map_err(|e| format!("{e:#}"))
        } else {
            Err(format!("no gains file {}: put the student's controller YAML there", file.display()))
        };
        if let Err(e) = &r {
            eprintln!("  {s}: {e}");
        }
        rows.push((s.clone(), r));
    }
    let mut csv = String::from("student,score,figures_met,figures,missed,error\n");
    let q = braco_assignment::class::csv_field;
    let runs: Vec<class::StudentRun> =
        rows.iter().map(|(s, r)| class::StudentRun::from_pid(s, r.as_ref().map_err(String::as_str))).collect();
    for st in &runs {
        let (met, of) = st.categories.values().fold((0, 0), |(m, o), (a, b)| (m + a, o + b));
        let missed: Vec<String> = st.findings.iter().map(|(f, n)| format!("{f}: {n}")).collect();
        csv.push_str(&format!(
            "{},{:.1},{met},{of},{},{}\n",
            q(&st.student),
            st.score,
            q(&missed.join("; ")),
            q(st.error.as_deref().unwrap_or(""))
        ));
    }
    let table = dir.join("grades-pid.csv");
    std::fs::write(&table, &csv).with_context(|| format!("cannot write {}", table.display()))?;
    let run = class::Run {
        time: std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64()),
        kind: "pid".into(),
        robot: robot.name.clone(),
        // A "case" of the PID lab is a joint's step.
        cases: rows.iter().filter_map(|(_, r)| r.as_ref().ok()).map(|r| r.joints.len()).max().unwrap_or(0),
        seed: 0,
        students: runs.clone(),
    };
    let history = class::append(dir, &run)?;
    if a.json {
        let v: Vec<serde_json::Value> = rows
            .iter()
            .map(|(s, r)| match r {
                Ok(rep) => serde_json::json!({ "student": s, "score": rep.score(), "report": rep }),
                Err(e) => serde_json::json!({ "student": s, "score": 0.0, "error": e }),
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("gradebook: braco grade pid on {}, --spec {}", robot.name, a.spec.as_deref().unwrap_or(""));
        println!("  {:<16} {:>6}  figures missed", "student", "score");
        for st in &runs {
            let missed: Vec<String> = st.findings.iter().map(|(f, n)| format!("{f} ({n} joint(s))")).collect();
            let why = st.error.clone().unwrap_or_else(|| if missed.is_empty() { "none".into() } else { missed.join(", ") });
            println!("  {:<16} {:>4.0} %  {why}", st.student, st.score);
        }
        println!("the class in {:.1} s; CSV: {}", began.elapsed().as_secs_f64(), table.display());
        println!("history: {} (`braco grade report {}` draws what the class learned)", history.display(), dir.display());
    }
    Ok(())
}

/// One gains file, judged on the arm: each position controller's step, against `spec`.
async fn grade_gains(a: &GradeArgs, robot: &Robot, gains: &std::path::Path, spec: &Spec) -> anyhow::Result<PidReport> {
    let config = ControllerConfig::from_file(gains)?;
    let file = std::fs::canonicalize(gains).with_context(|| format!("{}", gains.display()))?;
    let mut steps = Vec::new();
    for (name, c) in config.position_controllers() {
        let joint = c.joint.as_deref().with_context(|| format!("{}: controller `{name}` names no `joint`", gains.display()))?;
        let j = robot.joint(joint).map_err(|_| {
            let joints: Vec<&str> = robot.joints.iter().filter(|j| j.kind.is_movable()).map(|j| j.name.as_str()).collect();
            anyhow::anyhow!(
                "{}: controller `{name}` drives joint `{joint}`, which {} does not have; its joints: {}",
                gains.display(),
                robot.name,
                joints.join(", ")
            )
        })?;
        steps.push((name.to_string(), joint.to_string(), j.limits, j.kind == JointKind::Prismatic));
    }
    anyhow::ensure!(
        !steps.is_empty(),
        "{}: no position controller (effort_controllers/JointPositionController) to step; the PID lab judges those",
        gains.display()
    );

    let began = std::time::Instant::now();
    let ns = Namespace::new(&robot.name)?;
    let endpoint = super::connect::free_loopback_endpoint()?;
    let arm_net = ConnectArgs { listen: vec![endpoint.clone()], no_multicast: true, ..Default::default() };
    let grader_net = ConnectArgs { connect: vec![endpoint], no_multicast: true, ..Default::default() };
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let (robot_arg, arm_ns) = (a.robot.clone(), ns.clone());
    let arm = super::launch::GraderArm { controllers: Some(file.clone()), kinematics: false, paused: false };
    let arm = super::launch::spawn_grader_arm(robot_arg, arm_ns, arm_net, arm, stopped);
    let session = grader_net.open().await?;
    let result = step_each(&session, &ns, &steps, spec, a).await;
    braco_runtime::close(&session).await;
    super::grade::stop_arm(stop, arm).await;
    Ok(PidReport {
        robot: robot.name.clone(),
        gains: gains.display().to_string(),
        spec: *spec,
        joints: result?,
        grader_time: began.elapsed().as_secs_f64(),
    })
}

/// Commands `to` and waits for the controller manager's report of that step.
async fn step(
    command: &Publisher<Float64>,
    responses: &mut Subscriber<StepResponse>,
    controller: &str,
    to: f64,
) -> anyhow::Result<StepResponse> {
    command.put(&Float64 { data: to }).await?;
    tokio::time::timeout(WAIT, async {
        loop {
            let r = responses.recv().await?;
            if (r.to - to).abs() < 1e-9 {
                return anyhow::Ok(r);
            }
        }
    })
    .await
    .map_err(|_| anyhow::anyhow!("no step response from `{controller}` within {} s", WAIT.as_secs()))?
}

/// Steps each controller's joint in turn from where it rests, and judges its response.
async fn step_each(
    session: &zenoh::Session,
    ns: &Namespace,
    steps: &[(String, String, braco_robot::Limits, bool)],
    spec: &Spec,
    a: &GradeArgs,
) -> anyhow::Result<Vec<JointStep>> {
    let mut states: Subscriber<JointState> = Subscriber::on(session, topics::JOINT_STATES.key(ns), Queue::KeepLast(1)).await?;
    let mut out = Vec::new();
    for (controller, joint, limits, prismatic) in steps {
        let mut responses: Subscriber<StepResponse> =
            Subscriber::on(session, topics::controller_step_response(controller)?.key(ns), Queue::Fifo(16)).await?;
        let command: Publisher<Float64> =
            Publisher::on(session, topics::controller_command(controller)?.key(ns), braco_msgs::Format::Postcard).await?;
        let rest = tokio::time::timeout(WAIT, async {
            loop {
                let js = states.recv().await?;
                if let Some(q) = js.name.iter().position(|n| n == joint).and_then(|i| js.position.get(i)) {
                    return anyhow::Ok(*q);
                }
            }
        })
        .await
        .map_err(|_| anyhow::anyhow!("no joint state of `{joint}` within {} s: the arm did not start", WAIT.as_secs()))??;
        // Up, unless that leaves the joint's limits: then down.
        let to = if rest + a.step <= limits.upper { rest + a.step } else { rest - a.step };
        anyhow::ensure!(
            to >= limits.lower,
            "joint `{joint}` cannot take a step of {} from {rest:.3} within [{}, {}]: give a smaller --step",
            a.step,
            limits.lower,
            limits.upper
        );
        command.wait_for_subscriber(WAIT).await;
        if !a.json {
            eprintln!("  {controller} ({joint}): a step from {rest:.3} to {to:.3}");
        }
        let response = step(&command, &mut responses, controller, to).await?;
        // Back to where it rested, so that the next joint starts from the same pose; that
        // step's figures are not judged.
        step(&command, &mut responses, controller, rest).await?;
        let checks = pid::judge(spec, &response, if *prismatic { "m" } else { "rad" });
        out.push(JointStep { controller: controller.clone(), joint: joint.clone(), response, checks });
    }
    Ok(out)
}
