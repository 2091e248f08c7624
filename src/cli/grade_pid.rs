//! `braco grade pid GAINS.yaml --spec overshoot=5%,settling=0.5s,error=0.01`: the PID lab.
//!
//! The arm runs in this process with the student's controllers (simulator in lockstep: the
//! same gains give the same figures on any machine, at any load), on a loopback-only network.
//! Each position controller in turn gets a step from where its joint rests; the controller
//! manager's `P/<controller>/step_response` is judged against the specification
//! (`braco_assignment::pid`).

use std::time::Duration;

use anyhow::Context;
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
    let gains = a
        .file
        .as_deref()
        .context("`braco grade pid` needs the gains: braco grade pid GAINS.yaml --spec overshoot=5%,settling=0.5s,error=0.01")?;
    let spec: Spec =
        a.spec.as_deref().context("`braco grade pid` needs --spec, e.g. --spec overshoot=5%,settling=0.5s,error=0.01")?.parse()?;
    anyhow::ensure!(a.step.is_finite() && a.step > 0.0, "--step must be a positive number (rad, or m for a prismatic joint)");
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
    let arm = tokio::spawn(async move {
        let until = async move { stopped.await.unwrap_or(()) };
        super::launch::simulate(&robot_arg, &arm_ns, &arm_net, Some(&file), false, until).await
    });
    let session = grader_net.open().await?;
    let result = step_each(&session, &ns, &steps, &spec, a).await;
    braco_runtime::close(&session).await;
    super::grade::stop_arm(stop, arm).await;
    let joints = result?;
    let report = PidReport {
        robot: robot.name.clone(),
        gains: gains.display().to_string(),
        spec,
        joints,
        grader_time: began.elapsed().as_secs_f64(),
    };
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
