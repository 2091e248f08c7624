//! `braco record` writes what was on Zenoh to a bag (a ROS 2 one by default, or braco's own
//! format); `braco replay` puts the same messages back, in order, under the recorded or
//! another namespace. The Python tests (tests/python/test_bags.py) read braco's bags with
//! ROS 2 readers and replay bags that ROS 2 tools wrote.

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
async fn a_ros2_bag_replays_the_same_messages_in_order_under_a_new_namespace() {
    record_and_replay("ros2", "run").await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_recording_in_braco_s_format_replays_the_same_messages_too() {
    record_and_replay("braco", "run.mcap").await;
}

async fn record_and_replay(format: &str, output: &str) {
    let port = free_port();
    let session = listening_session(port).await;
    let dir = std::env::temp_dir().join(format!("braco-bag-{port}-{format}"));
    let _ = std::fs::remove_dir_all(&dir); // a failed run's leftovers: braco never overwrites a recording
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(output);

    let recorder = braco(port, &["record", "bagtest", "-o", file.to_str().unwrap(), "--duration", "6", "--format", format])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let talker = node(&session, "bagtest", "talker").await;
    let publisher = talker.publisher(&topics::JOINT_STATES).await.unwrap();
    // Once the recorder's subscription is seen, 100 states at 100 Hz.
    assert!(publisher.wait_for_subscriber(Duration::from_secs(20)).await, "the recorder's subscription did not come within 20 s");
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
    // The replay waits for the listener's subscription before its first put.
    assert_eq!(got.len(), 100, "{} of 100 messages came back", got.len());
    // Same contents, same order: stamps strictly increase and positions match what was sent.
    for w in got.windows(2) {
        assert!(w[1].stamp > w[0].stamp);
    }
    for m in &got {
        let i = (m.stamp / 0.01).round() as usize;
        let sent = state(i);
        // A ROS 2 stamp is whole nanoseconds.
        assert!((m.stamp - sent.stamp).abs() < 1e-9, "{} against {}", m.stamp, sent.stamp);
        assert_eq!(JointState { stamp: sent.stamp, ..m.clone() }, sent);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn replaying_a_file_that_is_not_a_bag_says_so() {
    let dir = std::env::temp_dir().join(format!("braco-bag-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("notes.mcap");
    std::fs::write(&file, b"just some text").unwrap();
    let out = run_with_timeout(braco(free_port(), &["replay", file.to_str().unwrap()]), Duration::from_secs(20));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("is neither an MCAP nor an sqlite3 file"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).ok();
}
