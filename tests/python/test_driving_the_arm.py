"""The paper's stage 4: plain eclipse-zenoh scripts drive the simulated arm of `braco launch`."""

import json
import math
import threading

import pytest

from _common import client_config, first_message, run_example, wait_for_subscriber  # noqa: E402
import braco_msgs  # noqa: E402


@pytest.fixture(scope="module")
def demo(demo_flags):
    """The flags of the module's default launch (conftest)."""
    return demo_flags


def script(name, *args, flags, ok=True):
    r, results = run_example(name, *args, *flags)
    assert (r.returncode == 0) == ok, r.stdout + r.stderr
    return r, results


def test_watch_joints_prints_joint_states(demo):
    r, _ = script("watch_joints.py", "--count", "3", flags=demo)
    assert r.stdout.count("base_to_00") == 3


def test_an_fk_goal_reaches_the_pose_fk_predicts_within_a_millimetre(demo):
    r, [result] = script("move_joints.py", 0.3, 0.5, 0.2, flags=demo)
    assert result["status"] == "succeeded", result
    assert result["position_error"] < 1e-3
    assert all(abs(m - c) < 2e-3 for m, c in zip(result["measured"], [0.3, 0.5, 0.2]))


def test_an_ik_goal_brings_the_tip_within_a_millimetre(demo):
    r, [result] = script("move_to.py", 1.0, 0.5, 2.0, flags=demo)
    assert result["status"] == "succeeded", result
    assert result["position_error"] < 1e-3
    assert len(result["solutions"]) >= 1


def test_an_unreachable_target_says_why_and_nothing_moves(demo):
    _, [before] = script("move_joints.py", 0.0, 0.4, 0.4, flags=demo)
    r, [result] = script("move_to.py", 9.0, 0.0, 1.0, flags=demo, ok=False)
    assert result["status"] == "rejected"
    assert "outside the workspace" in result["message"]
    assert all(abs(a - b) < 2e-3 for a, b in zip(result["measured"], before["measured"]))


def test_a_goal_with_the_wrong_joint_count_is_rejected(demo):
    r, [result] = script("move_joints.py", 0.1, 0.2, flags=demo, ok=False)
    assert result["status"] == "rejected"
    assert "expected 3 positions" in result["message"]


def test_a_cartesian_move_keeps_the_tip_on_the_straight_line(demo):

    import zenoh

    script("move_to.py", 1.0, -0.3, 2.0, flags=demo)
    start, end = (1.0, -0.3, 2.0), (1.0, 0.3, 2.0)
    samples, lock = [], threading.Lock()

    def on_pose(sample):
        p = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))["pose"]["position"]
        with lock:
            samples.append((p["x"], p["y"], p["z"]))

    conf = client_config(demo[1])
    with zenoh.open(conf) as session:
        session.declare_subscriber("arm_model/ee_pose", on_pose)
        first_message(session, "arm_model/ee_pose")  # the subscription is live
        _, [result] = script("move_to.py", *end, "--cartesian", flags=demo)
    assert result["status"] == "succeeded", result
    assert result["position_error"] < 1e-3

    def off_line(p):
        # Distance from the segment start-end (along y here).
        return math.hypot(p[0] - start[0], p[2] - start[2])

    moving = [p for p in samples if start[1] + 0.02 < p[1] < end[1] - 0.02]
    assert len(moving) > 10, f"only {len(moving)} samples along the move"
    worst = max(off_line(p) for p in moving)
    print(f"cartesian move: worst distance from the line {worst * 1000:.1f} mm")
    # 2-4 mm on an idle machine; the demo runs in real time, and on a loaded machine
    # (CI, 2 cores) the controllers can answer late and the tip strays further (11 mm seen).
    assert worst < 0.015, f"the tip left the straight line by {worst * 1000:.1f} mm"


def test_draw_circle_reaches_every_point(demo):
    r, points = script("draw_circle.py", "--points", "6", flags=demo)
    assert len(points) == 7
    assert all(p["position_error"] < 1e-3 for p in points)


def test_goals_with_missing_fields_nan_or_outside_limits_get_a_clear_result(demo):
    import zenoh

    results, all_three = {}, threading.Condition()

    def on_result(s):
        with all_three:
            results.setdefault(braco_msgs.decode(s.payload.to_bytes(), str(s.encoding))["id"], s)
            all_three.notify_all()

    conf = client_config(demo[1])
    with zenoh.open(conf) as session:
        session.declare_subscriber("arm_model/fk/result", on_result)
        pub = session.declare_publisher("arm_model/fk/goal", encoding=zenoh.Encoding.APPLICATION_JSON)
        wait_for_subscriber(pub, "the kinematics node")
        pub.put(json.dumps({"id": "missing"}))
        pub.put('{"id": "nan", "position": [0.1, NaN, 0.2]}')
        pub.put(json.dumps({"id": "limits", "position": [0.0, 2.5, 0.0]}))
        with all_three:
            all_three.wait_for(lambda: len(results) == 3, timeout=15)
    decoded = {k: braco_msgs.decode(v.payload.to_bytes(), str(v.encoding)) for k, v in results.items()}
    assert set(decoded) == {"missing", "nan", "limits"}, decoded.keys()
    assert all(r["status"] == "rejected" for r in decoded.values())
    assert "position" in decoded["missing"]["message"]
    assert "00_to_01" in decoded["limits"]["message"] and "outside its limits" in decoded["limits"]["message"]
    assert decoded["nan"]["message"]


def test_a_goal_with_a_duration_takes_that_long(demo):
    script("move_joints.py", 0.0, 0.3, 0.3, flags=demo)
    _, [result] = script("move_joints.py", 0.4, 0.5, 0.1, "--duration", "3", flags=demo)
    assert result["status"] == "succeeded", result
    assert 3.0 <= result["time_to_settle"] < 5.0, result["time_to_settle"]
    assert result["position_error"] < 1e-3
