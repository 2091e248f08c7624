//! Typed topics between a node in this process and `braco` processes, over real Zenoh.

mod common;

use std::time::Duration;

use braco_msgs::{topics, Float64, JointState, Log, LogLevel, Topic};
use braco_runtime::Queue;
use common::*;

#[tokio::test(flavor = "multi_thread")]
async fn a_json_message_from_topic_pub_reaches_a_typed_subscriber() {
    let port = free_port();
    let session = listening_session(port).await;
    let n = node(&session, "arm_model", "listener").await;
    let cmd = topics::controller_command("joint1_position_controller").unwrap();
    let mut sub = n.subscriber(&cmd, Queue::Fifo(8)).await.unwrap();
    let out = tokio::task::spawn_blocking(move || {
        run_with_timeout(braco(port, &["topic", "pub", "/arm_model/joint1_position_controller/command", "0.5"]), Duration::from_secs(20))
    })
    .await
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let msg = within(10.0, "the command", sub.recv()).await.unwrap();
    assert_eq!(msg, Float64 { data: 0.5 });
}

#[tokio::test(flavor = "multi_thread")]
async fn topic_echo_prints_postcard_messages_as_json() {
    let port = free_port();
    let session = listening_session(port).await;
    let n = node(&session, "arm_model", "talker").await;
    let publisher = n.publisher(&topics::JOINT_STATES).await.unwrap();
    let echo = braco(port, &["topic", "echo", "arm_model/joint_states", "--count", "1", "--json", "--timeout", "15"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let msg = JointState { stamp: 1.5, name: vec!["base_to_00".into()], position: vec![0.25], velocity: vec![0.0], effort: vec![] };
    let waiter = tokio::task::spawn_blocking(move || wait_with_timeout(echo, Duration::from_secs(20)));
    while !waiter.is_finished() {
        publisher.put(&msg).await.unwrap();
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let out = waiter.await.unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let line: serde_json::Value = serde_json::from_str(stdout(&out).lines().next().unwrap()).unwrap();
    assert_eq!(line["type"], "JointState");
    assert_eq!(line["msg"], serde_json::to_value(&msg).unwrap());
}

#[tokio::test(flavor = "multi_thread")]
async fn garbage_is_reported_on_rosout_and_the_subscriber_goes_on() {
    let port = free_port();
    let session = listening_session(port).await;
    let n = node(&session, "arm_model", "listener").await;
    let mut sub = n.subscriber(&topics::JOINT_STATES, Queue::Fifo(8)).await.unwrap();
    let observer = node(&session, "arm_model", "observer").await;
    let mut rosout = observer.subscriber(&topics::ROSOUT, Queue::Fifo(8)).await.unwrap();
    // Garbage bytes, then JSON of the wrong shape, then a good message: from another process.
    let key = "arm_model/joint_states";
    for args in [
        vec!["topic", "pub", key, r#"{"name": ["a"], "positon": [1]}"#],
        vec!["topic", "pub", key, r#"{"name": ["a"], "position": [1.0]}"#],
    ] {
        let out = tokio::task::spawn_blocking(move || run_with_timeout(braco(port, &args), Duration::from_secs(20))).await.unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
    }
    session.put(key, vec![0xffu8, 0x00, 0x13]).encoding("application/postcard;JointState").await.unwrap();
    session.put(key, r#"{"name": ["b"], "position": [2.0]}"#).encoding("application/json").await.unwrap();
    let first = within(10.0, "the first good message", sub.recv()).await.unwrap();
    assert_eq!(first.name, ["a"]);
    let second = within(10.0, "the second good message", sub.recv()).await.unwrap();
    assert_eq!(second.name, ["b"]);
    let mut reports: Vec<Log> = Vec::new();
    while reports.len() < 2 {
        reports.push(within(10.0, "the rosout reports", rosout.recv()).await.unwrap());
    }
    assert!(reports.iter().all(|r| r.level == LogLevel::Warn && r.key == key && r.node == "listener"));
    assert!(reports[0].msg.contains("positon"), "{}", reports[0].msg);
    assert!(reports[1].msg.contains("expected a JointState"), "{}", reports[1].msg);
}

#[tokio::test(flavor = "multi_thread")]
async fn topic_list_and_node_list_find_nodes_through_liveliness() {
    let port = free_port();
    let session = listening_session(port).await;
    let n = node(&session, "lab/alice/arm_model", "sim").await;
    let _p = n.publisher(&topics::JOINT_STATES).await.unwrap();
    let _s = n.subscriber(&Topic::<Float64>::new("joint1_position_controller/command").unwrap(), Queue::Fifo(4)).await.unwrap();
    let nodes =
        tokio::task::spawn_blocking(move || run_with_timeout(braco(port, &["node", "list"]), Duration::from_secs(20))).await.unwrap();
    assert!(stdout(&nodes).lines().any(|l| l == "/lab/alice/arm_model/sim"), "{}{}", stdout(&nodes), stderr(&nodes));
    let topics =
        tokio::task::spawn_blocking(move || run_with_timeout(braco(port, &["topic", "list"]), Duration::from_secs(20))).await.unwrap();
    let text = stdout(&topics);
    assert!(text.contains("/lab/alice/arm_model/joint_states [JointState] 1 publisher(s), 0 subscriber(s)"), "{text}");
    assert!(text.contains("/lab/alice/arm_model/joint1_position_controller/command [Float64] 0 publisher(s), 1 subscriber(s)"), "{text}");
    drop(n);
}

#[test]
fn a_router_that_is_not_there_gives_a_clear_error() {
    let port = free_port(); // nobody listens here
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_braco"));
    cmd.args(["topic", "echo", "x", "--mode", "client", "--connect", &format!("tcp/127.0.0.1:{port}"), "--no-multicast"]);
    let out = run_with_timeout(cmd, Duration::from_secs(30));
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("could not open a Zenoh session") && err.contains("braco router"), "{err}");
}

#[test]
fn an_invalid_key_is_named_in_the_error() {
    let out = run_with_timeout(braco(free_port(), &["topic", "pub", "arm_model/*/command", "1"]), Duration::from_secs(20));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("`arm_model/*/command` is not a valid name"), "{}", stderr(&out));
    let out = run_with_timeout(braco(free_port(), &["topic", "pub", "arm_model/x", "1", "--type", "Float32"]), Duration::from_secs(20));
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("unknown message type `Float32`; known types: Float64,") && err.contains("JointState"), "{err}");
    let out =
        run_with_timeout(braco(free_port(), &["topic", "pub", "arm_model/x", "[1, 2]", "--type", "Float64"]), Duration::from_secs(20));
    assert!(stderr(&out).contains("expected a Float64") && stderr(&out).contains("wrong JSON shape"), "{}", stderr(&out));
}
