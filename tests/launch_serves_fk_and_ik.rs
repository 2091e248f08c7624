//! `braco launch` (the built-in demo) as a real process: FK and IK services answer, ee_pose
//! follows joint_states, a bad launch file names its line, and SIGTERM stops it cleanly.

mod common;

use std::{process::Stdio, time::Duration};

use braco_msgs::services::{FK_COMPUTE, IK_SOLVE};
use braco_msgs::{topics, JointGoal, JointState, MotionStatus, PoseGoal};
use braco_runtime::Queue;
use common::*;

#[tokio::test(flavor = "multi_thread")]
async fn the_demo_launch_answers_fk_and_ik_and_stops_on_sigterm() {
    let port = free_port();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_braco"))
        .args(["launch", "--listen", &format!("tcp/127.0.0.1:{port}"), "--no-multicast"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let session = braco_runtime::SessionConfig::loopback(&[format!("tcp/127.0.0.1:{port}")]).open().await.unwrap();
    let n = node(&session, "arm_model", "student").await;
    let fk = n.client(&FK_COMPUTE).unwrap();
    let goal = JointGoal { position: vec![0.5, 0.3, -0.6], ..Default::default() };
    let mut pose = None;
    for _ in 0..100 {
        if let Ok(p) = fk.call(&goal, Duration::from_millis(500)).await {
            pose = Some(p);
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let pose = pose.expect("fk/compute never answered");
    // The closed form: r = sin 0.3 + 0.8 sin(-0.3), z = 1.4 + cos 0.3 + 0.8 cos(-0.3).
    let r = 0.3f64.sin() + 0.8 * (-0.3f64).sin();
    assert!((pose.pose.position.x - r * 0.5f64.cos()).abs() < 1e-9);
    assert!((pose.pose.position.z - (1.4 + 0.3f64.cos() + 0.8 * 0.3f64.cos())).abs() < 1e-9);
    assert_eq!(pose.child_frame_id, "ee_link");

    let ik = n.client(&IK_SOLVE).unwrap();
    let p = pose.pose.position;
    let result =
        ik.call(&PoseGoal { id: "t".into(), position: [p.x, p.y, p.z], ..Default::default() }, Duration::from_secs(5)).await.unwrap();
    assert_eq!(result.status, MotionStatus::Succeeded, "{}", result.message);
    assert!(result.solutions.iter().any(|q| (q[0] - 0.5).abs() < 1e-6 && (q[1] - 0.3).abs() < 1e-6 && (q[2] + 0.6).abs() < 1e-6));
    let far = ik.call(&PoseGoal { position: [9.0, 0.0, 1.0], ..Default::default() }, Duration::from_secs(5)).await.unwrap();
    assert_eq!(far.status, MotionStatus::Rejected);
    assert!(far.message.contains("outside the workspace"), "{}", far.message);
    let bad = fk.call(&JointGoal { position: vec![0.1], ..Default::default() }, Duration::from_secs(5)).await.unwrap_err();
    assert!(bad.to_string().contains("expected 3 positions"), "{bad}");

    let mut ee = n.subscriber(&topics::EE_POSE, Queue::KeepLast(1)).await.unwrap();
    let js = n.publisher(&topics::JOINT_STATES).await.unwrap();
    let state = JointState {
        stamp: 7.0,
        name: vec!["base_to_00".into(), "00_to_01".into(), "01_to_02".into()],
        position: vec![0.5, 0.3, -0.6],
        ..Default::default()
    };
    let got = within(15.0, "ee_pose", async {
        loop {
            js.put(&state).await.unwrap();
            // The demo's own joint_states stream too: wait for the answer to ours.
            if let Ok(Some(p)) = tokio::time::timeout(Duration::from_millis(200), ee.recv()).await.map(Result::ok) {
                if p.stamp == 7.0 {
                    return p;
                }
            }
        }
    })
    .await;
    assert_eq!(got.stamp, 7.0);
    assert!((got.pose.position.z - pose.pose.position.z).abs() < 1e-9);

    // The simulated arm follows a command typed at the command line, in real time.
    let mut joint_states = n.subscriber(&topics::JOINT_STATES, Queue::KeepLast(1)).await.unwrap();
    let out = tokio::task::spawn_blocking(move || {
        run_with_timeout(braco(port, &["topic", "pub", "arm_model/joint2_position_controller/command", "0.5"]), Duration::from_secs(20))
    })
    .await
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let reached = within(20.0, "the shoulder to reach 0.5 rad", async {
        loop {
            let s = joint_states.recv().await.unwrap();
            if s.stamp != 7.0 && (s.position[1] - 0.5).abs() < 1e-3 {
                return s;
            }
        }
    })
    .await;
    assert_eq!(reached.name, ["base_to_00", "00_to_01", "01_to_02"]);

    std::process::Command::new("kill").args(["-TERM", &pid.to_string()]).status().unwrap();
    let out = tokio::task::spawn_blocking(move || wait_with_timeout(child, Duration::from_secs(20))).await.unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("stopping"));
}

#[test]
fn a_launch_file_with_a_typo_names_the_field_and_line() {
    let dir = std::env::temp_dir().join(format!("braco-launch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.launch.yaml");
    std::fs::write(&file, "robot: arm_model\nnodes:\n  - name: k\n    nod: kinematics\n").unwrap();
    let out = run_with_timeout(braco(free_port(), &["launch", file.to_str().unwrap()]), Duration::from_secs(20));
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("unknown field `nod`") && err.contains("line 4"), "{err}");
    std::fs::write(&file, "robot: arm_model\nnodes:\n  - name: k\n    node: kinematix\n").unwrap();
    let out = run_with_timeout(braco(free_port(), &["launch", file.to_str().unwrap()]), Duration::from_secs(20));
    assert!(stderr(&out).contains("unknown kind `kinematix`"), "{}", stderr(&out));
}

#[tokio::test(flavor = "multi_thread")]
async fn full_pose_ik_on_the_six_dof_arm_through_the_node() {
    let port = free_port();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_braco"))
        .args(["run", "kinematics", "--robot", "ur5", "--listen", &format!("tcp/127.0.0.1:{port}"), "--no-multicast"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let session = braco_runtime::SessionConfig::loopback(&[format!("tcp/127.0.0.1:{port}")]).open().await.unwrap();
    let n = node(&session, "ur5", "student").await;
    let fk = n.client(&FK_COMPUTE).unwrap();
    let q = vec![0.3, -1.2, 1.1, -0.6, 0.8, 0.4];
    let mut target = None;
    for _ in 0..100 {
        if let Ok(p) = fk.call(&JointGoal { position: q.clone(), ..Default::default() }, Duration::from_millis(500)).await {
            target = Some(p);
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let target = target.expect("fk/compute never answered").pose;
    let (p, o) = (target.position, target.orientation);
    let goal = PoseGoal { id: "full".into(), position: [p.x, p.y, p.z], orientation: Some([o.x, o.y, o.z, o.w]), ..Default::default() };
    let r = n.client(&IK_SOLVE).unwrap().call(&goal, Duration::from_secs(5)).await.unwrap();
    assert_eq!(r.status, MotionStatus::Succeeded, "{}", r.message);
    let got = fk.call(&JointGoal { position: r.commanded.clone(), ..Default::default() }, Duration::from_secs(5)).await.unwrap().pose;
    let dp = ((got.position.x - p.x).powi(2) + (got.position.y - p.y).powi(2) + (got.position.z - p.z).powi(2)).sqrt();
    let dot = (got.orientation.x * o.x + got.orientation.y * o.y + got.orientation.z * o.z + got.orientation.w * o.w).abs();
    assert!(dp < 1e-5, "position error {dp} m");
    assert!(2.0 * dot.min(1.0).acos() < 1e-4, "orientation off by {} rad", 2.0 * dot.min(1.0).acos());
    std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let out = tokio::task::spawn_blocking(move || wait_with_timeout(child, Duration::from_secs(20))).await.unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
}
