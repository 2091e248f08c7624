//! The closed loop (simulator + controller manager on arm_model): real-time factor in
//! lockstep with both nodes in one process and in two processes, and the jitter of the 1 kHz
//! loop in real-time mode (intervals between `clock` messages, seen by a third session).
//!
//!     cargo bench --bench closed_loop

use std::{
    process::{Command, Stdio},
    time::{Duration, Instant},
};

use braco_msgs::topics;
use braco_runtime::{Namespace, Node, NodeOptions, Queue, SessionConfig};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn launch_file(dir: &std::path::Path, name: &str, nodes: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("robot: arm_model\nnodes:\n{nodes}")).unwrap();
    path
}

const SIM_LOCKSTEP: &str = "  - name: sim\n    node: sim\n    params: {mode: lockstep, initial: [0.0, 0.3, 0.6]}\n";
const SIM_REALTIME: &str = "  - name: sim\n    node: sim\n    params: {mode: realtime, initial: [0.0, 0.3, 0.6]}\n";
const CONTROL: &str = "  - name: controller_manager\n    node: controller_manager\n";

/// Simulated seconds per wall second, from the clock seen over `wall` seconds.
async fn rtf(node: &Node, wall: f64) -> f64 {
    let mut clock = node.subscriber(&topics::CLOCK, Queue::KeepLast(1)).await.unwrap();
    let first = tokio::time::timeout(Duration::from_secs(30), clock.recv()).await.expect("no clock").unwrap();
    let t = Instant::now();
    tokio::time::sleep(Duration::from_secs_f64(wall)).await;
    let last = clock.recv().await.unwrap();
    (last.clock - first.clock) / t.elapsed().as_secs_f64()
}

fn spawn(file: &std::path::Path, flags: &[String]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_braco"))
        .arg("launch")
        .arg(file)
        .args(flags)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("braco-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let ns = Namespace::new("arm_model").unwrap();
        for (label, files) in [
            ("lockstep, one process", vec![launch_file(&dir, "one.yaml", &format!("{SIM_LOCKSTEP}{CONTROL}"))]),
            ("lockstep, two processes", vec![launch_file(&dir, "sim.yaml", SIM_LOCKSTEP), launch_file(&dir, "cm.yaml", CONTROL)]),
        ] {
            let port = free_port();
            let listen = vec!["--listen".to_string(), format!("tcp/127.0.0.1:{port}"), "--no-multicast".into()];
            let connect = vec!["--connect".to_string(), format!("tcp/127.0.0.1:{port}"), "--no-multicast".into()];
            let mut children = vec![spawn(&files[0], &listen)];
            std::thread::sleep(Duration::from_millis(500));
            for f in &files[1..] {
                children.push(spawn(f, &connect));
            }
            let session = SessionConfig::loopback(&[format!("tcp/127.0.0.1:{port}")]).open().await.unwrap();
            let node = Node::new(&session, &ns, "bench", NodeOptions::default()).await.unwrap();
            let r = rtf(&node, 3.0).await;
            println!("{label:<28} real-time factor {r:>6.2}×");
            for mut c in children {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
        // Real time: the intervals between clock messages (the loop runs the steps that are due
        // and sleeps 1 ms, so steps come in small bursts).
        let port = free_port();
        let file = launch_file(&dir, "rt.yaml", &format!("{SIM_REALTIME}{CONTROL}"));
        let mut child = spawn(&file, &["--listen".into(), format!("tcp/127.0.0.1:{port}"), "--no-multicast".into()]);
        let session = SessionConfig::loopback(&[format!("tcp/127.0.0.1:{port}")]).open().await.unwrap();
        let node = Node::new(&session, &ns, "bench", NodeOptions::default()).await.unwrap();
        let mut clock = node.subscriber(&topics::CLOCK, Queue::Fifo(100_000)).await.unwrap();
        let first = tokio::time::timeout(Duration::from_secs(30), clock.recv()).await.expect("no clock").unwrap();
        let (t0, mut arrivals) = (Instant::now(), Vec::new());
        let mut last_sim = first.clock;
        while t0.elapsed() < Duration::from_secs(3) {
            let c = clock.recv().await.unwrap();
            arrivals.push((t0.elapsed().as_secs_f64(), c.clock));
            last_sim = c.clock;
        }
        let wall = t0.elapsed().as_secs_f64();
        // Lag of simulated time behind the wall clock, sampled at every message, from the
        // message that came soonest (the first one may itself have come late).
        let mut lag: Vec<f64> = arrivals.iter().map(|(w, s)| (w - (s - first.clock)) * 1e3).collect();
        lag.sort_by(f64::total_cmp);
        let base = lag[0];
        lag.iter_mut().for_each(|l| *l -= base);
        let mut gaps: Vec<f64> = arrivals.windows(2).map(|w| (w[1].0 - w[0].0) * 1e3).collect();
        gaps.sort_by(f64::total_cmp);
        let pct = |v: &[f64], p: f64| v[((v.len() - 1) as f64 * p) as usize];
        println!(
            "realtime: {:.0} steps/s (real-time factor {:.3}×); clock message gaps p50 {:.3} ms, p99 {:.3} ms; sim-time lag behind the wall clock p50 {:.3} ms, p99 {:.3} ms",
            arrivals.len() as f64 / wall,
            (last_sim - first.clock) / wall,
            pct(&gaps, 0.5),
            pct(&gaps, 0.99),
            pct(&lag, 0.5),
            pct(&lag, 0.99)
        );
        let _ = child.kill();
        let _ = child.wait();
    });
    std::fs::remove_dir_all(dir).ok();
}
