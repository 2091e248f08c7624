//! The byte test vectors that `msgs/python/braco_msgs.py` is checked against.
//!
//! This test writes every message type in both formats to `msgs/python/test_vectors.json`
//! and fails when the checked-in file differs (the wire format drifted): run it with
//! `BRACO_BLESS=1` to accept a deliberate change, then update the Python codec.

// Test vectors are literal values the Python codec must decode to the bit (0.7071…, 3.14):
// written out, not as the std constants they resemble.
#![allow(clippy::approx_constant)]

use braco_msgs::*;
use serde_json::{json, Value};

fn vector<T: Message>(msg: &T) -> Value {
    json!({
        "type": T::TYPE,
        "json": serde_json::to_value(msg).unwrap(),
        "postcard_hex": hex(&msg.encode(Format::Postcard)),
    })
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn pose(x: f64) -> Pose {
    Pose {
        position: Point { x, y: -0.25, z: 1.5e-3 },
        orientation: Quaternion { x: 0.0, y: 0.7071067811865476, z: 0.0, w: 0.7071067811865476 },
    }
}

fn vectors() -> Vec<Value> {
    vec![
        vector(&Float64 { data: 0.5 }),
        vector(&Float64 { data: -1e300 }),
        vector(&StepResponse {
            stamp: 1.0,
            controller: "joint1_position_controller".into(),
            joint: "base_to_00".into(),
            from: 0.0,
            to: 0.5,
            rise_time: 0.7,
            overshoot: 1.5,
            settling_time: 1.4,
            band: 0.01,
            steady_state_error: -0.0002,
            settled: true,
        }),
        vector(&Bool { data: true }),
        vector(&VelocityGoal { id: "line-1".into(), linear: [0.05, 0.0, -0.025], duration: 1.5 }),
        vector(&CollisionCheck { configurations: vec![vec![0.5, 0.25], vec![-0.5, 0.25]], motion: true }),
        vector(&CollisionReport { free: vec![true, false], contact: "link `a` touches obstacle `box`".into() }),
        vector(&TrajectoryGoal {
            id: "cubic-1".into(),
            profile: "cubic".into(),
            via: vec![vec![0.0, 0.5], vec![0.25, -1.0]],
            times: vec![0.0, 2.0],
            max_velocity: vec![1.0, 1.5],
            max_acceleration: vec![2.0, 2.5],
            dt: 0.01,
        }),
        vector(&Jacobian {
            name: vec!["a".into(), "b".into()],
            position: vec![0.1, -0.2],
            matrix: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0],
            manipulability: 0.25,
            message: String::new(),
        }),
        vector(&UInt64 { data: 300 }),
        vector(&JointState {
            stamp: 1.25,
            name: vec!["base_to_00".into(), "00_to_01".into(), "01_to_02".into()],
            position: vec![0.1, -0.2, 3.14],
            velocity: vec![0.0, 1.0, -1.0],
            effort: vec![],
        }),
        vector(&JointState::default()),
        vector(&JointEfforts { stamp: 0.001, step: 300, name: vec!["j".into()], effort: vec![12.5] }),
        vector(&JointPositions { stamp: 0.002, step: 301, name: vec!["j".into(), "k".into()], position: vec![0.25, -1.5] }),
        vector(&JointControllerState {
            stamp: 2.0,
            joint: "base_to_00".into(),
            set_point: 1.0,
            process_value: 0.9,
            process_value_dot: 0.1,
            error: 0.1,
            time_step: 0.001,
            command: 10.0,
            p: 100.0,
            i: 0.01,
            d: 10.0,
            i_clamp: 0.0,
            antiwindup: true,
        }),
        vector(&Point { x: 1.0, y: 2.0, z: 3.0 }),
        vector(&Quaternion::default()),
        vector(&pose(0.3)),
        vector(&PoseStamped { stamp: 3.5, frame_id: "world".into(), child_frame_id: "ee_link".into(), pose: pose(1.0) }),
        vector(&LinkPoses { stamp: 0.02, name: vec!["base_link".into(), "link_00".into()], pose: vec![pose(0.0), pose(0.1)] }),
        vector(&Clock { clock: 12.345, step: 12345 }),
        vector(&JointGoal { id: "g1".into(), name: vec![], position: vec![0.5, 0.2, -0.3], duration: None }),
        vector(&JointGoal { id: String::new(), name: vec!["a".into()], position: vec![1.0], duration: Some(2.0) }),
        vector(&PoseGoal {
            id: "ik-1".into(),
            position: [1.0, 0.5, 1.2],
            orientation: None,
            tip: None,
            branch: None,
            cartesian: false,
            duration: None,
        }),
        vector(&PoseGoal {
            id: "ik-2".into(),
            position: [0.4, 0.0, 0.6],
            orientation: Some([0.0, 1.0, 0.0, 0.0]),
            tip: Some("tool0".into()),
            branch: Some("front_up".into()),
            cartesian: true,
            duration: Some(1.5),
        }),
        vector(&MotionResult {
            stamp: 4.0,
            id: "g1".into(),
            status: MotionStatus::TimedOut,
            message: "did not settle".into(),
            name: vec!["a".into(), "b".into()],
            commanded: vec![0.5, 0.2],
            measured: vec![0.49, 0.21],
            predicted: pose(0.5),
            reached: pose(0.51),
            position_error: 0.01,
            time_to_settle: 1.75,
            solutions: vec![vec![0.5, 0.2], vec![-0.5, 2.9]],
        }),
        vector(&JointTrajectoryPoint {
            positions: vec![0.1, 0.2],
            velocities: vec![],
            accelerations: vec![],
            effort: vec![],
            time_from_start: 0.5,
        }),
        vector(&JointTrajectory {
            stamp: 0.0,
            joint_names: vec!["a".into()],
            points: vec![
                JointTrajectoryPoint {
                    positions: vec![0.0],
                    velocities: vec![],
                    accelerations: vec![],
                    effort: vec![],
                    time_from_start: 0.0,
                },
                JointTrajectoryPoint {
                    positions: vec![1.0],
                    velocities: vec![0.0],
                    accelerations: vec![0.0],
                    effort: vec![],
                    time_from_start: 2.0,
                },
            ],
        }),
        vector(&Log {
            stamp: 0.0,
            level: LogLevel::Warn,
            node: "sim".into(),
            key: "arm_model/hardware/effort".into(),
            msg: "ünïcode ok".into(),
        }),
        vector(&SceneObject {
            name: "shelf/1".into(),
            shape: "box".into(),
            size: vec![0.3, 0.8, 0.02],
            pose: pose(0.55),
            mesh: String::new(),
        }),
        vector(&PlanningScene {
            stamp: 2.0,
            frame_id: "base_link".into(),
            objects: vec![SceneObject { name: "ground".into(), shape: "half-space".into(), ..Default::default() }],
        }),
        vector(&PlanGoal { id: "p1".into(), target: Some([0.4, 0.2, 0.3]), seed: 7, max_iterations: Some(1000), ..Default::default() }),
        vector(&PlanGoal::default()),
        vector(&PlanResult {
            stamp: 3.5,
            id: "p1".into(),
            status: MotionStatus::Rejected,
            message: "the start is in collision".into(),
            name: vec!["a".into(), "b".into()],
            path: vec![vec![0.0, 0.1], vec![0.2, 0.3]],
            trajectory: JointTrajectory {
                stamp: 0.0,
                joint_names: vec!["a".into(), "b".into()],
                points: vec![JointTrajectoryPoint { positions: vec![0.0, 0.1], time_from_start: 0.0, ..Default::default() }],
            },
            iterations: 12,
            planning_time: 0.001,
            measured: vec![],
        }),
    ]
}

#[test]
fn python_test_vectors_match_the_rust_encoding() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python/test_vectors.json");
    let expected = serde_json::to_string_pretty(&json!({
        "comment": "Written by msgs/tests/test_vectors.rs; do not edit. BRACO_BLESS=1 cargo test -p braco-msgs regenerates it.",
        "types": MESSAGE_TYPES,
        "vectors": vectors(),
    }))
    .unwrap()
        + "\n";
    if std::env::var_os("BRACO_BLESS").is_some() {
        std::fs::write(&path, &expected).unwrap();
    }
    let found = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        found == expected,
        "{} is out of date: the wire format changed. If that is deliberate, run \
         `BRACO_BLESS=1 cargo test -p braco-msgs` and update msgs/python/braco_msgs.py",
        path.display()
    );
}

#[test]
fn every_type_has_a_test_vector() {
    let v = vectors();
    for t in MESSAGE_TYPES {
        assert!(v.iter().any(|x| x["type"] == *t), "no test vector for {t}");
    }
}

#[test]
fn every_vector_decodes_back_from_both_formats() {
    for v in vectors() {
        let t = v["type"].as_str().unwrap();
        let bytes: Vec<u8> = (0..v["postcard_hex"].as_str().unwrap().len() / 2)
            .map(|i| u8::from_str_radix(&v["postcard_hex"].as_str().unwrap()[2 * i..2 * i + 2], 16).unwrap())
            .collect();
        let enc = Format::Postcard.encoding(t);
        assert_eq!(registry::to_json(t, &bytes, Some(&enc)).unwrap(), v["json"], "{t} postcard");
        let text = serde_json::to_vec(&v["json"]).unwrap();
        assert_eq!(registry::to_json(t, &text, None).unwrap(), v["json"], "{t} untagged JSON");
    }
}

#[test]
fn a_float64_command_accepts_a_bare_number() {
    assert_eq!(Float64::decode(b"0.5", None).unwrap().data, 0.5);
    assert_eq!(Float64::decode(b" -2 ", Some(JSON_ENCODING)).unwrap().data, -2.0);
    assert_eq!(Float64::decode(br#"{"data": 1.5}"#, Some("text/plain")).unwrap().data, 1.5);
}

#[test]
fn garbage_gives_an_error_naming_the_type_and_the_problem() {
    let e = JointState::decode(&[0xff, 0x00, 0x13], Some("application/postcard;JointState")).unwrap_err();
    assert_eq!(e.expected, "JointState");
    assert!(e.reason.contains("postcard"), "{e}");

    let e = JointGoal::decode(br#"{"positon": [1, 2]}"#, Some(JSON_ENCODING)).unwrap_err();
    assert!(e.to_string().contains("positon"), "a typo in a field should be named: {e}");

    let e = JointState::decode(&Float64 { data: 1.0 }.encode(Format::Postcard), Some("application/postcard;Float64")).unwrap_err();
    assert!(e.reason.contains("is a Float64"), "{e}");

    let e = Float64::decode(b"hello", None).unwrap_err();
    assert!(e.to_string().contains("not JSON"), "{e}");

    let e = Float64::decode(b"1", Some("image/png")).unwrap_err();
    assert!(e.reason.contains("unsupported encoding"), "{e}");
}

#[test]
fn untagged_postcard_from_clients_that_send_no_encoding_still_decodes() {
    let msg = Clock { clock: 1.0, step: 1000 };
    assert_eq!(Clock::decode(&msg.encode(Format::Postcard), None).unwrap(), msg);
}
