//! A TLS classroom on loopback, as `braco classroom init` writes it: the router and everyone's
//! sessions opened from the files, a student's rules bound to their certificate, and every
//! wrong file refused with words that say which (another classroom's, an expired one, a plain
//! `tcp/` configuration). `braco classroom check` finds what is wrong in a folder.
//! (tests/python/test_classroom_tls.py looks at the packets, across network namespaces.)

mod common;

use std::{path::Path, process::Command, time::Duration};

use common::*;

/// `braco classroom init` into `dir/NAME` for alice and bob, the router on loopback `port`.
fn init(dir: &Path, name: &str, port: u16, extra: &[&str]) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let roster = dir.join("roster.txt");
    std::fs::write(&roster, "alice\nbob\n").unwrap();
    let out_dir = dir.join(name);
    let mut c = Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args(["classroom", "init", "--roster", roster.to_str().unwrap(), "--out", out_dir.to_str().unwrap()])
        .args(["--router-host", "127.0.0.1", "--listen", &format!("tls/127.0.0.1:{port}")])
        .args(extra);
    let out = run_with_timeout(c, Duration::from_secs(30));
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("TLS: every link is encrypted"), "{}", stdout(&out));
    out_dir
}

async fn open(file: &Path) -> zenoh::Result<zenoh::Session> {
    zenoh::open(zenoh::Config::from_file(file).unwrap()).await
}

/// `braco topic echo KEY --count 1 --config FILE`, which must fail to connect: its stderr.
fn refused(file: &Path) -> String {
    let mut c = Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args(["topic", "echo", "lab/alice/x", "--count", "1", "--config", file.to_str().unwrap()]);
    let out = run_with_timeout(c, Duration::from_secs(60));
    assert!(!out.status.success(), "a wrong file connected: {}", stdout(&out));
    stderr(&out)
}

fn check(dir: &Path) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args(["classroom", "check", dir.to_str().unwrap()]);
    run_with_timeout(c, Duration::from_secs(30))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_tls_classroom_serves_its_own_files_and_refuses_every_other_with_a_reason() {
    let port = free_port();
    let dir = std::env::temp_dir().join(format!("braco-tls-{}", std::process::id()));
    let lab = init(&dir, "lab", port, &[]);
    let other = init(&dir, "other", port, &[]);
    let expired = init(&dir, "expired", port, &["--start", "2020-01-01", "--days", "30"]);
    for f in ["router.json5", "alice.json5", "teacher.json5", "passwords.txt"] {
        let text = std::fs::read_to_string(lab.join(f)).unwrap();
        assert!(!text.contains("tcp/"), "{f} still speaks plain TCP");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(lab.join(f)).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o600, "{f} is readable by others");
        }
    }

    let _router = within(30.0, "the router", open(&lab.join("router.json5"))).await.expect("the router did not start");
    let teacher = within(30.0, "the teacher", open(&lab.join("teacher.json5"))).await.expect("the teacher was refused");
    let alice = within(30.0, "alice", open(&lab.join("alice.json5"))).await.expect("alice was refused");
    let heard = teacher.declare_subscriber("lab/**").await.unwrap();
    // The teacher hears alice in her space; her put into bob's is dropped at the router
    // (same link, same order: the first sample the teacher gets is the one allowed).
    within(30.0, "alice's put", async {
        loop {
            alice.put("lab/bob/arm/x", "forged").await.unwrap();
            alice.put("lab/alice/arm/x", "mine").await.unwrap();
            if let Ok(Ok(s)) = tokio::time::timeout(Duration::from_millis(200), heard.recv_async()).await {
                let key = s.key_expr().as_str().to_string();
                assert_eq!(key, "lab/alice/arm/x", "the router let alice write into bob's space");
                break;
            }
        }
    })
    .await;

    // Another classroom's file, an expired one, a plain TCP configuration: refused, in words.
    assert!(within(30.0, "the other classroom", open(&other.join("alice.json5"))).await.is_err(), "another classroom's file got in");
    let e = refused(&other.join("alice.json5"));
    assert!(e.contains("another classroom"), "{e}");
    let e = refused(&expired.join("alice.json5"));
    assert!(e.contains("certificate expired on 2020-01-31"), "{e}");
    let plain = dir.join("plain.json5");
    std::fs::write(
        &plain,
        format!("{{mode: 'client', connect: {{endpoints: ['tcp/127.0.0.1:{port}']}}, scouting: {{multicast: {{enabled: false}}}}}}"),
    )
    .unwrap();
    let e = refused(&plain);
    assert!(e.contains("speaks TLS") && e.contains("tls/"), "{e}");

    // The router still serves everyone else.
    let bob = within(30.0, "bob", open(&lab.join("bob.json5"))).await.expect("bob was refused after the others");
    within(30.0, "bob's put", async {
        loop {
            bob.put("lab/bob/arm/x", "bob").await.unwrap();
            if let Ok(Ok(s)) = tokio::time::timeout(Duration::from_millis(200), heard.recv_async()).await {
                if s.key_expr().as_str() == "lab/bob/arm/x" {
                    break;
                }
            }
        }
    })
    .await;
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn check_passes_a_fresh_classroom_and_names_each_problem_of_a_spoiled_one() {
    let dir = std::env::temp_dir().join(format!("braco-tls-check-{}", std::process::id()));
    let lab = init(&dir, "lab", 7447, &[]);
    let out = check(&lab);
    assert!(out.status.success(), "{}{}", stdout(&out), stderr(&out));
    assert!(stdout(&out).contains("3 people, 1 room(s), TLS") && stdout(&out).contains("no problem found"), "{}", stdout(&out));

    let other = init(&dir, "other", 7447, &[]);
    let soon = init(&dir, "soon", 7447, &["--days", "3"]);
    let expired = init(&dir, "expired", 7447, &["--start", "2020-01-01", "--days", "30"]);
    std::fs::copy(other.join("alice.json5"), lab.join("alice.json5")).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(lab.join("bob.json5"), std::fs::Permissions::from_mode(0o644)).unwrap();
    }
    std::fs::remove_file(lab.join("teacher.json5")).unwrap();
    let out = check(&lab);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("alice.json5: trusts the CA") && e.contains("another classroom"), "{e}");
    assert!(e.contains("alice.json5: its certificate is not signed by this classroom's CA"), "{e}");
    #[cfg(unix)]
    assert!(e.contains("bob.json5 can be read by others (mode 644)") && e.contains("chmod 600"), "{e}");
    assert!(e.contains("teacher.json5 is missing"), "{e}");

    let out = check(&expired);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("alice.json5: its certificate expired on 2020-01-31"), "{}", stderr(&out));
    let out = check(&soon);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("warning: alice.json5: its certificate expires on"), "{}", stdout(&out));
    std::fs::remove_dir_all(&dir).ok();
}
