//! Services and parameters between this process and `braco` processes.

mod common;

use std::time::Duration;

use braco_msgs::{Clock, Float64, Service};
use braco_runtime::in_range;
use common::*;

/// The doubler's refusal.
#[derive(Debug, thiserror::Error)]
#[error("{0} is not a finite number")]
struct NotFinite(f64);

#[tokio::test(flavor = "multi_thread")]
async fn a_service_answers_a_typed_client_and_the_cli() {
    let port = free_port();
    let session = listening_session(port).await;
    let n = node(&session, "arm_model", "doubler").await;
    let service: Service<Float64, Float64> = Service::fixed("doubler/double");
    let _h = n
        .serve(&service, |x: Float64| async move {
            if x.data.is_finite() {
                Ok(Float64 { data: 2.0 * x.data })
            } else {
                Err(NotFinite(x.data))
            }
        })
        .await
        .unwrap();
    let client_session = SessionConfig_connect(port).await;
    let c = node(&client_session, "arm_model", "caller").await;
    let client = c.client(&service).unwrap();
    let answer = within(10.0, "the answer", client.call(&Float64 { data: 1.5 }, Duration::from_secs(5))).await.unwrap();
    assert_eq!(answer.data, 3.0);

    let out = tokio::task::spawn_blocking(move || {
        run_with_timeout(braco(port, &["service", "call", "arm_model/doubler/double", "21"]), Duration::from_secs(20))
    })
    .await
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["data"], 42.0);

    // A request of the wrong type is refused with the reason; the service goes on.
    let out = tokio::task::spawn_blocking(move || {
        run_with_timeout(braco(port, &["service", "call", "arm_model/doubler/double", r#"{"clock": 1}"#]), Duration::from_secs(20))
    })
    .await
    .unwrap();
    assert!(!out.status.success());
    assert!(stderr(&out).contains("expected a Float64"), "{}", stderr(&out));
    let again = client.call(&Float64 { data: 2.0 }, Duration::from_secs(5)).await.unwrap();
    assert_eq!(again.data, 4.0);
    let _ = Clock::default();
}

#[allow(non_snake_case)]
async fn SessionConfig_connect(port: u16) -> zenoh::Session {
    braco_runtime::SessionConfig::loopback(&[format!("tcp/127.0.0.1:{port}")]).open().await.unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn param_set_changes_a_live_value_and_refuses_bad_ones() {
    let port = free_port();
    let session = listening_session(port).await;
    let n = node(&session, "arm_model", "controller_manager").await;
    let p = n.declare_param("joint1_position_controller/pid/p", 100.0, "proportional gain, N·m/rad", in_range(0.0, 1e6)).unwrap();

    let get = tokio::task::spawn_blocking(move || {
        run_with_timeout(
            braco(port, &["param", "get", "arm_model/controller_manager", "joint1_position_controller/pid/p"]),
            Duration::from_secs(20),
        )
    })
    .await
    .unwrap();
    assert!(get.status.success(), "{}", stderr(&get));
    assert_eq!(serde_json::from_str::<serde_json::Value>(&stdout(&get)).unwrap()["value"], 100.0);

    let set = tokio::task::spawn_blocking(move || {
        run_with_timeout(
            braco(port, &["param", "set", "/arm_model/controller_manager", "joint1_position_controller/pid/p", "150"]),
            Duration::from_secs(20),
        )
    })
    .await
    .unwrap();
    assert!(set.status.success(), "{}", stderr(&set));
    assert_eq!(p.get(), 150.0);

    for (value, reason) in [("-5", "outside"), ("\"fast\"", "wrong type")] {
        let bad = tokio::task::spawn_blocking(move || {
            run_with_timeout(
                braco(port, &["param", "set", "arm_model/controller_manager", "joint1_position_controller/pid/p", value]),
                Duration::from_secs(20),
            )
        })
        .await
        .unwrap();
        assert!(!bad.status.success());
        assert!(stderr(&bad).contains(reason), "{}", stderr(&bad));
        assert_eq!(p.get(), 150.0, "a refused value must leave the old one");
    }

    let list = tokio::task::spawn_blocking(move || {
        run_with_timeout(braco(port, &["param", "list", "arm_model/controller_manager"]), Duration::from_secs(20))
    })
    .await
    .unwrap();
    assert!(stdout(&list).contains("proportional gain"), "{}", stdout(&list));
}
