//! `braco record` writes what was on Zenoh to an MCAP file; `braco replay` puts the same
//! bytes back, in order, under the recorded or another namespace.

mod common;

use std::{process::Stdio, time::Duration};

use braco_msgs::{topics, JointState};
use braco_runtime::Queue;
use common::*;

fn state(i: usize) -> JointState {
    JointState {
        stamp: i as f64 * 0.01,
        name: vec!["a".into(), "b".into()],
        position: vec![i as f64, -(i as f64)],
        velocity: vec![0.5; 2],
        effort: vec![],
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_recording_replays_the_same_messages_in_order_under_a_new_namespace() {
    let port = free_port();
    let session = listening_session(port).await;
    let dir = std::env::temp_dir().join(format!("braco-bag-{port}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("run.mcap");

    let recorder = braco(port, &["record", "bagtest", "-o", file.to_str().unwrap(), "--duration", "3"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let talker = node(&session, "bagtest", "talker").await;
    let publisher = talker.publisher(&topics::JOINT_STATES).await.unwrap();
    // Give the recorder time to connect and subscribe, then publish 100 states at 100 Hz.
    tokio::time::sleep(Duration::from_millis(1200)).await;
    for i in 0..100 {
        publisher.put(&state(i)).await.unwrap();
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let out = wait_with_timeout(recorder, Duration::from_secs(20));
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("recorded"), "{}", stderr(&out));

    let listener = node(&session, "bagcopy", "listener").await;
    let mut sub = listener.subscriber(&topics::JOINT_STATES, Queue::Fifo(1000)).await.unwrap();
    let replay = run_with_timeout(
        braco(port, &["replay", file.to_str().unwrap(), "--namespace", "bagcopy", "--rate", "4"]),
        Duration::from_secs(30),
    );
    assert!(replay.status.success(), "{}", stderr(&replay));
    let mut got = Vec::new();
    while let Ok(Ok(m)) = tokio::time::timeout(Duration::from_millis(500), sub.recv()).await {
        got.push(m);
    }
    assert!(got.len() >= 90, "only {} of 100 messages came back", got.len());
    // Same contents, same order: stamps strictly increase and positions match what was sent.
    for w in got.windows(2) {
        assert!(w[1].stamp > w[0].stamp);
    }
    for m in &got {
        let i = (m.stamp / 0.01).round() as usize;
        assert_eq!(m, &state(i));
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn replaying_a_file_that_is_not_mcap_says_so() {
    let dir = std::env::temp_dir().join(format!("braco-bag-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("notes.mcap");
    std::fs::write(&file, b"just some text").unwrap();
    let out = run_with_timeout(braco(free_port(), &["replay", file.to_str().unwrap()]), Duration::from_secs(20));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("is not an MCAP file"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}
