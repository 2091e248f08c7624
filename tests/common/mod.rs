//! Helpers for the end-to-end tests: real Zenoh sessions on loopback, real `braco` processes.
#![allow(dead_code)]

use std::{
    process::{Child, Command, Output, Stdio},
    time::{Duration, Instant},
};

use braco_runtime::{Namespace, Node, NodeOptions, SessionConfig};

/// A free TCP port on loopback.
pub(crate) fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A session that listens on `port` (others connect to it), multicast off.
pub(crate) async fn listening_session(port: u16) -> zenoh::Session {
    SessionConfig { listen: vec![format!("tcp/127.0.0.1:{port}")], no_multicast: true, ..SessionConfig::loopback(&[]) }
        .open()
        .await
        .unwrap()
}

pub(crate) async fn node(session: &zenoh::Session, ns: &str, name: &str) -> Node {
    Node::new(session, &Namespace::new(ns).unwrap(), name, NodeOptions::default()).await.unwrap()
}

/// `braco ARGS --connect tcp/127.0.0.1:PORT --no-multicast`.
pub(crate) fn braco(port: u16, args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args(args).args(["--connect", &format!("tcp/127.0.0.1:{port}"), "--no-multicast"]);
    c.env("RUST_LOG", "warn").stdin(Stdio::null());
    c
}

/// Runs a command to completion within `timeout`, killing it otherwise.
pub(crate) fn run_with_timeout(mut cmd: Command, timeout: Duration) -> Output {
    let child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    wait_with_timeout(child, timeout)
}

pub(crate) fn wait_with_timeout(mut child: Child, timeout: Duration) -> Output {
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if start.elapsed() > timeout {
            child.kill().ok();
            let out = child.wait_with_output().unwrap();
            panic!(
                "process timed out after {timeout:?}\nstdout: {}\nstderr: {}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

pub(crate) fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Waits for a future with a timeout, so that a hang fails the test instead of CI.
pub(crate) async fn within<T>(secs: f64, what: &str, f: impl std::future::Future<Output = T>) -> T {
    tokio::time::timeout(Duration::from_secs_f64(secs), f).await.unwrap_or_else(|_| panic!("timed out waiting for {what}"))
}

/// A child process that is killed (and reaped) when this goes out of scope, whatever happens
/// in the test: a failed assertion must not leave a router running.
pub(crate) struct Killed(pub Child);

impl Drop for Killed {
    fn drop(&mut self) {
        self.0.kill().ok();
        self.0.wait().ok();
    }
}

/// Waits until the child's stdout (piped) prints a line containing `needle`, at most
/// `timeout`; the line. Its stdout is read to the end in a thread from then on, so the pipe
/// never fills; what came before the line is in the panic message if it does not come.
pub(crate) fn wait_for_line(child: &mut Child, needle: &str, timeout: Duration) -> String {
    use std::io::BufRead;
    let out = child.stdout.take().expect("the child's stdout is piped");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let deadline = Instant::now() + timeout;
    let mut seen = Vec::new();
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(line) if line.contains(needle) => {
                // Keep draining in the background: the sender's thread ends with the pipe.
                std::thread::spawn(move || for _ in rx {});
                return line;
            }
            Ok(line) => seen.push(line),
            Err(_) => panic!("no line with `{needle}` within {timeout:?}; stdout so far:\n{}", seen.join("\n")),
        }
    }
}
