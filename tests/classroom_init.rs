//! `braco classroom init` as a teacher runs it: the files it writes, a bad roster, and a
//! second run that would change everyone's password.

mod common;

use std::time::Duration;

use common::*;

fn init(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args([
        "classroom",
        "init",
        "--roster",
        dir.join("roster.txt").to_str().unwrap(),
        "--out",
        dir.join("lab").to_str().unwrap(),
        "--router-host",
        "10.0.0.1",
    ])
    .args(extra);
    run_with_timeout(c, Duration::from_secs(20))
}

#[test]
fn init_writes_every_configuration_and_refuses_to_overwrite_a_classroom_without_force() {
    let dir = std::env::temp_dir().join(format!("braco-classroom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("roster.txt"), "alice\nbob,pw-bob\n").unwrap();
    let out = init(&dir, &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    for f in ["router.json5", "passwords.txt", "alice.json5", "bob.json5", "teacher.json5", "ca.pem", "classroom.json"] {
        assert!(dir.join("lab").join(f).exists(), "{f} missing");
    }
    let passwords = std::fs::read_to_string(dir.join("lab/passwords.txt")).unwrap();
    assert!(passwords.contains("bob:pw-bob\n") && passwords.contains("alice:") && passwords.contains("teacher:"), "{passwords}");
    let alice = std::fs::read_to_string(dir.join("lab/alice.json5")).unwrap();
    assert!(alice.contains("tls/10.0.0.1:7447") && alice.contains("\"client\"") && alice.contains("connect_certificate_base64"), "{alice}");

    let again = init(&dir, &[]);
    assert!(!again.status.success());
    assert!(stderr(&again).contains("already holds a classroom") && stderr(&again).contains("--force"), "{}", stderr(&again));
    assert_eq!(std::fs::read_to_string(dir.join("lab/passwords.txt")).unwrap(), passwords, "a refused run changed the passwords");
    assert!(init(&dir, &["--force"]).status.success());
    // --plain: TCP, no certificates.
    assert!(init(&dir, &["--force", "--plain"]).status.success());
    let alice = std::fs::read_to_string(dir.join("lab/alice.json5")).unwrap();
    assert!(alice.contains("tcp/10.0.0.1:7447") && !alice.contains("tls"), "{alice}");
    let wrong = init(&dir, &["--force", "--listen", "tcp/0.0.0.0:7447"]);
    assert!(stderr(&wrong).contains("listen with TLS") && stderr(&wrong).contains("--plain"), "{}", stderr(&wrong));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_malformed_roster_names_each_bad_line() {
    let dir = std::env::temp_dir().join(format!("braco-classroom-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("roster.txt"), "alice\nAlice Smith\nalice\n").unwrap();
    let out = init(&dir, &[]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(
        e.contains("roster.txt:2: `Alice Smith` is not a valid student name") && e.contains("roster.txt:3: `alice` is on the roster twice"),
        "{e}"
    );
    assert!(!dir.join("lab").exists(), "nothing is written for a bad roster");
    std::fs::remove_dir_all(&dir).ok();
}
