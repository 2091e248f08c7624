//! `restart: on-failure`: a launch file's node in a process of its own, started again when it
//! dies (ROS 2 launch's `respawn: true`).
//!
//! Nodes without a restart policy are tasks of the launch process, which is cheapest. A node
//! with one runs as `braco run KIND …` in a child process, so that a crash of any kind (a
//! panic, an abort, `kill -9`) takes down only that node; the launch process waits for it
//! and starts it again after a pause that doubles with each quick failure (0.5 s up to 8 s,
//! back to 0.5 s once it has run 30 s). A node that exits with status 0 stopped on purpose
//! and is not restarted.
//!
//! The child dies with the launch process (Linux `PR_SET_PDEATHSIG`), so a launch killed
//! with `kill -9` leaves no node behind; on Ctrl-C the launch process asks each child to
//! stop (SIGINT) and kills those still running 10 s later.

use std::{
    process::{ExitStatus, Stdio},
    time::{Duration, Instant},
};

use tokio::{process::Command, sync::watch};

/// When a node is started again.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub(super) enum Restart {
    /// Never: the node is a task of the launch process (the default).
    #[default]
    Never,
    /// In its own process, started again whenever it exits with an error or is killed.
    OnFailure,
}

/// The first pause before a restart, doubled after each quick failure up to [`MAX_PAUSE`].
const FIRST_PAUSE: Duration = Duration::from_millis(500);
const MAX_PAUSE: Duration = Duration::from_secs(8);
/// A node that ran this long before it failed is restarted after [`FIRST_PAUSE`] again.
const HEALTHY: Duration = Duration::from_secs(30);
/// How long a child has to stop after SIGINT before it is killed.
const STOP_GRACE: Duration = Duration::from_secs(10);

/// One supervised node: the command that runs it and how it is named in messages.
pub(super) struct Supervised {
    /// `/ns/name (kind)`.
    pub label: String,
    /// `braco run KIND …`, complete.
    pub args: Vec<String>,
}

/// Runs `node` until `stop` turns true, restarting it after each failure. Every start, exit
/// and restart is printed, with the process id (for `kill`) and the exit status.
pub(super) async fn supervise(node: Supervised, mut stop: watch::Receiver<bool>) {
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            println!("  {}: cannot find the braco program to start it: {e}", node.label);
            return;
        }
    };
    let mut pause = FIRST_PAUSE;
    let mut restarts = 0u32;
    loop {
        let mut cmd = Command::new(&exe);
        cmd.args(&node.args).stdin(Stdio::null()).kill_on_drop(true);
        // The child gets its connection, namespace and format on its command line only.
        for var in ["BRACO_LISTEN", "BRACO_PREFIX", "BRACO_CONNECT", "BRACO_MODE", "BRACO_ZENOH_CONFIG", "BRACO_NO_MULTICAST"] {
            cmd.env_remove(var);
        }
        die_with_parent(&mut cmd);
        let mut child = match cmd.spawn() {
            Ok(c) => c,
            Err(e) => {
                println!("  {}: cannot start its process: {e}", node.label);
                return;
            }
        };
        let pid = child.id().unwrap_or(0);
        println!("started node {} as process {pid}, restart: on-failure", node.label);
        let started = Instant::now();
        let status = tokio::select! {
            s = child.wait() => s,
            _ = stopped(&mut stop) => {
                stop_child(&mut child, &node.label).await;
                return;
            }
        };
        if *stop.borrow() {
            return;
        }
        let status = match status {
            Ok(s) => s,
            Err(e) => {
                println!("  {}: lost its process {pid}: {e}", node.label);
                return;
            }
        };
        if status.success() {
            println!("node {} (process {pid}) exited normally; not restarted", node.label);
            return;
        }
        if started.elapsed() >= HEALTHY {
            pause = FIRST_PAUSE;
        }
        restarts += 1;
        println!(
            "node {} (process {pid}) {} after {:.1} s; restarting in {:.1} s (restart {restarts})",
            node.label,
            describe(status),
            started.elapsed().as_secs_f64(),
            pause.as_secs_f64()
        );
        tokio::select! {
            _ = tokio::time::sleep(pause) => {}
            _ = stopped(&mut stop) => return,
        }
        pause = (pause * 2).min(MAX_PAUSE);
    }
}

/// Returns once the launch is stopping.
async fn stopped(stop: &mut watch::Receiver<bool>) {
    // An error means the launch's sender is gone: it is stopping all the same.
    stop.wait_for(|s| *s).await.map(|_| ()).unwrap_or(());
}

/// "was killed by signal 9 (SIGKILL)" or "failed with exit code 1".
pub(super) fn describe(status: ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            let name = match sig {
                libc::SIGKILL => " (SIGKILL)",
                libc::SIGSEGV => " (SIGSEGV)",
                libc::SIGABRT => " (SIGABRT, a panic or an abort)",
                libc::SIGTERM => " (SIGTERM)",
                libc::SIGINT => " (SIGINT)",
                _ => "",
            };
            return format!("was killed by signal {sig}{name}");
        }
    }
    match status.code() {
        Some(code) => format!("failed with exit code {code}"),
        None => format!("ended ({status})"),
    }
}

/// SIGINT, then SIGKILL after [`STOP_GRACE`].
pub(super) async fn stop_child(child: &mut tokio::process::Child, label: &str) {
    #[cfg(unix)]
    if let Some(pid) = child.id() {
        // SAFETY: kill(2) with a pid this process started and has not yet reaped.
        unsafe {
            libc::kill(pid as libc::pid_t, libc::SIGINT);
        }
    }
    if tokio::time::timeout(STOP_GRACE, child.wait()).await.is_err() {
        eprintln!("  {label}: did not stop within {} s of SIGINT; killing it", STOP_GRACE.as_secs());
        if let Err(e) = child.kill().await {
            eprintln!("  {label}: could not be killed: {e}");
        }
    }
}

/// Linux: the child gets SIGTERM when the launch process dies, however it dies.
pub(super) fn die_with_parent(cmd: &mut Command) {
    #[cfg(target_os = "linux")]
    // SAFETY: prctl is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    #[cfg(not(target_os = "linux"))]
    drop(cmd);
}
