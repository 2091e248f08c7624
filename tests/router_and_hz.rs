//! `braco router` is a real Zenoh router: clients that only know it reach each other;
//! `braco topic hz` measures the rate that arrives through it.

mod common;

use std::{process::Stdio, time::Duration};

use common::*;

fn client(port: u16, args: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args(args).args(["--mode", "client", "--connect", &format!("tcp/127.0.0.1:{port}"), "--no-multicast"]);
    c.stdin(Stdio::null());
    c
}

#[test]
fn clients_talk_through_the_router_and_hz_measures_the_rate() {
    let port = free_port();
    let mut router = Killed(
        std::process::Command::new(env!("CARGO_BIN_EXE_braco"))
            .args(["router", "--listen", &format!("tcp/127.0.0.1:{port}"), "--no-multicast"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    wait_for_line(&mut router.0, "listening on", Duration::from_secs(60));
    let echo = client(port, &["topic", "echo", "lab/alice/arm_model/x", "--count", "1", "--json", "--timeout", "20"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let hz = client(port, &["topic", "hz", "lab/alice/arm_model/x", "--duration", "4"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // `topic pub` waits for a subscriber (Zenoh's matching status) before its first message.
    let publisher = run_with_timeout(
        client(port, &["topic", "pub", "lab/alice/arm_model/x", "1.5", "--type", "Float64", "--rate", "20", "--count", "50"]),
        Duration::from_secs(30),
    );
    assert!(publisher.status.success(), "{}", stderr(&publisher));
    let out = wait_with_timeout(echo, Duration::from_secs(30));
    assert!(out.status.success(), "{}", stderr(&out));
    let line: serde_json::Value = serde_json::from_str(stdout(&out).lines().next().unwrap()).unwrap();
    assert_eq!(line["msg"]["data"], 1.5);
    let rate = wait_with_timeout(hz, Duration::from_secs(30));
    let text = stdout(&rate);
    let last = text.lines().rfind(|l| l.contains("average rate")).unwrap_or_else(|| panic!("no rate in {text}"));
    let hz: f64 = last.split("average rate ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!((10.0..=30.0).contains(&hz), "measured {hz} Hz for a 20 Hz publisher: {last}");
}
