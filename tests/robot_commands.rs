//! `braco robot|fk|ik` as a student types them.

mod common;

use std::{process::Command, time::Duration};

use common::*;

fn braco(args: &[&str]) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_braco"));
    c.args(args);
    run_with_timeout(c, Duration::from_secs(60))
}

#[test]
fn fk_prints_the_tip_pose_as_json() {
    let out = braco(&["fk", "arm_model", "0", "0", "0", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["link"], "ee_link");
    assert_eq!(v["position"], serde_json::json!([0.0, 0.0, 3.2]));
    assert_eq!(v["orientation"], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
}

#[test]
fn ik_solutions_land_on_the_target_when_fed_back_to_fk() {
    let out = braco(&["ik", "arm_model", "1.0", "0.5", "2.0", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    let sols = v["solutions"].as_array().unwrap();
    assert!(!sols.is_empty());
    for q in sols {
        let q: Vec<String> = q.as_array().unwrap().iter().map(|x| x.as_f64().unwrap().to_string()).collect();
        let mut args = vec!["fk", "arm_model"];
        args.extend(q.iter().map(String::as_str));
        args.push("--json");
        let fk: serde_json::Value = serde_json::from_str(&stdout(&braco(&args))).unwrap();
        let p: Vec<f64> = fk["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert!((p[0] - 1.0).abs() < 1e-6 && (p[1] - 0.5).abs() < 1e-6 && (p[2] - 2.0).abs() < 1e-6, "{p:?}");
    }
}

#[test]
fn full_pose_ik_on_the_six_dof_arm() {
    let out = braco(&["ik", "ur5", "0.3", "0.2", "0.4", "0", "1", "0", "0", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["solver"], "closed_form");
    assert!(v["family"].as_str().unwrap().contains("three parallel axes"), "{v}");
    let sols = v["solutions"].as_array().unwrap();
    assert_eq!(sols.len(), 8, "{v}");
    assert!(v["position_error"].as_array().unwrap().iter().all(|e| e.as_f64().unwrap() < 1e-9));
    // Nearest motion from --from first, and --all lists every branch in text.
    let out = braco(&["ik", "ur5", "0.3", "0.2", "0.4", "0", "1", "0", "0", "--from", "0,-1,1,0,1,0", "--all"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert_eq!(text.lines().filter(|l| l.starts_with("  [")).count(), 8, "{text}");
    let motions: Vec<f64> = text
        .lines()
        .filter_map(|l| l.split("motion ").nth(1).and_then(|m| m.split_whitespace().next()).and_then(|m| m.parse().ok()))
        .collect();
    assert!(motions.windows(2).all(|w| w[0] <= w[1]), "{motions:?}");
}

#[test]
fn wrong_input_gives_errors_that_say_what_to_do() {
    let out = braco(&["fk", "arm_model", "0.1", "0.2"]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("expected 3 joint values (base_to_00, 00_to_01, 01_to_02), got 2"), "{}", stderr(&out));
    let out = braco(&["ik", "arm_model", "9", "0", "1"]);
    assert!(stderr(&out).contains("outside the workspace"), "{}", stderr(&out));
    let out = braco(&["robot", "info", "arm_modle"]);
    assert!(stderr(&out).contains("neither a built-in robot (arm_model, ur5, panda)"), "{}", stderr(&out));
    let out = braco(&["fk", "arm_model", "0", "0", "0", "--tip", "hand"]);
    assert!(stderr(&out).contains("no link `hand`"), "{}", stderr(&out));
}

#[test]
fn robot_check_and_info_and_inertia() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = braco(&["robot", "check", &format!("{root}/robots/robot/tests/broken/lower_above_upper.urdf")]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("line 6: <joint name=\"j\">: lower limit 1 > upper limit -1"), "{}", stderr(&out));
    let out = braco(&["robot", "check", &format!("{root}/robots/descriptions/arm_model/urdf/arm_model.urdf.xacro")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let info = stdout(&braco(&["robot", "info", "ur5"]));
    assert!(info.contains("DH table (Standard") && info.contains("shoulder_pan_joint"), "{info}");
    let out = braco(&[
        "robot",
        "inertia",
        &format!("{root}/robots/descriptions/arm_model/meshes/link_00.stl"),
        "--density",
        "1024",
        "--scale",
        "0.001",
    ]);
    let text = stdout(&out);
    let mass: f64 = text.split("<mass value=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap();
    assert!((mass / 157.633 - 1.0).abs() < 0.01, "{text}");
}

#[test]
fn sim_run_writes_a_csv_a_spreadsheet_can_read() {
    let path = std::env::temp_dir().join(format!("braco-swing-{}.csv", std::process::id()));
    let out = braco(&["sim", "run", "arm_model", "--duration", "0.5", "--init", "0,0.5,0.5", "--csv", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,base_to_00,00_to_01,01_to_02,base_to_00.vel,00_to_01.vel,01_to_02.vel");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 501);
    assert_eq!(rows[0][..4], [0.0, 0.0, 0.5, 0.5]);
    assert!((rows[500][0] - 0.5).abs() < 1e-12);
    assert!(rows[500][2] > 0.6, "the arm falls forward under gravity: {:?}", rows[500]);
    std::fs::remove_file(&path).ok();
    let out = braco(&["sim", "run", "arm_model", "--effort", "1,2"]);
    assert!(stderr(&out).contains("--effort has 2 values; arm_model has 3 joints"), "{}", stderr(&out));
}
