"""The real eclipse-zenoh Python client against real braco processes."""

import json
import subprocess
import sys

import zenoh

from _common import BRACO, EXAMPLES, ROOT, client_config, first_message, free_port, wait_for_subscriber  # noqa: E402
import braco_msgs  # noqa: E402


def flags(port, listen=False):
    return (["--listen" if listen else "--connect", f"tcp/127.0.0.1:{port}"]) + ["--no-multicast"]


def test_eclipse_zenoh_matches_the_pinned_rust_version():
    cargo = (ROOT / "Cargo.toml").read_text()
    assert 'zenoh = { version = "=1.10.2"' in cargo
    from importlib.metadata import version

    assert version("eclipse-zenoh") == "1.10.2"


def test_a_plain_json_script_reaches_braco():
    port = free_port()
    echo = subprocess.Popen(
        [BRACO, "topic", "echo", "arm_model/joint1_position_controller/command", "--count", "1", "--json", "--timeout", "20"]
        + flags(port, listen=True),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    # (The publishers below wait for this subscriber: Zenoh's matching status.)
    pub = subprocess.run(
        [sys.executable, str(EXAMPLES / "publish_json.py"), "--value", "0.5", "--count", "3"] + flags(port),
        capture_output=True, text=True, timeout=30,
    )
    assert pub.returncode == 0, pub.stderr
    out, err = echo.communicate(timeout=30)
    assert echo.returncode == 0, err
    line = json.loads(out.splitlines()[0])
    assert line["msg"] == 0.5 and line["key"] == "arm_model/joint1_position_controller/command"


def test_python_decodes_postcard_that_braco_publishes():
    port = free_port()
    echo = subprocess.Popen(
        [sys.executable, str(EXAMPLES / "echo_postcard.py"), "--key", "arm_model/joint_states", "--count", "1", "--timeout", "20"]
        + flags(port, listen=True),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    # (The publishers below wait for this subscriber: Zenoh's matching status.)
    msg = {"stamp": 2.5, "name": ["base_to_00", "00_to_01"], "position": [0.1, -0.2], "velocity": [], "effort": []}
    pub = subprocess.run(
        [BRACO, "topic", "pub", "arm_model/joint_states", json.dumps(msg), "--type", "JointState", "--rate", "10", "--count", "20"] + flags(port),
        capture_output=True, text=True, timeout=30,
    )
    assert pub.returncode == 0, pub.stderr
    out, err = echo.communicate(timeout=30)
    assert echo.returncode == 0, err
    line = json.loads(out.splitlines()[0])
    assert line["type"] == "JointState"
    assert line["msg"] == msg


def test_python_postcard_is_read_by_braco_and_garbage_is_reported():
    port = free_port()
    echo = subprocess.Popen(
        [BRACO, "topic", "echo", "arm_model/fk/goal", "--count", "1", "--json", "--timeout", "20"] + flags(port, listen=True),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    # (The publishers below wait for this subscriber: Zenoh's matching status.)
    conf = client_config(f"tcp/127.0.0.1:{port}")
    payload, encoding = braco_msgs.encode("JointGoal", {"id": "py", "position": [0.5, 0.2, -0.3]})
    with zenoh.open(conf) as session:
        pub = session.declare_publisher("arm_model/fk/goal")
        wait_for_subscriber(pub, "braco topic echo")
        pub.put(b"\xff\xfe", encoding="application/postcard;JointGoal")
        pub.put(payload, encoding=encoding)
    out, err = echo.communicate(timeout=30)
    assert echo.returncode == 0, err
    assert "warning" in err and "arm_model/fk/goal" in err, err
    line = json.loads(out.splitlines()[0])
    assert line["msg"] == {"id": "py", "name": [], "position": [0.5, 0.2, -0.3], "duration": None}


def test_braco_format_json_makes_launch_publish_json_and_a_bad_value_is_named():
    import os

    port = free_port()
    env = dict(os.environ, BRACO_FORMAT="json")
    proc = subprocess.Popen([BRACO, "launch"] + flags(port, listen=True), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    try:
        with zenoh.open(client_config(f"tcp/127.0.0.1:{port}")) as session:
            sample = first_message(session, "arm_model/joint_states")
            assert "json" in str(sample.encoding), sample.encoding
            assert json.loads(sample.payload.to_bytes())["name"] == ["base_to_00", "00_to_01", "01_to_02"]
    finally:
        proc.terminate()
        proc.wait(timeout=20)
    bad = subprocess.run([BRACO, "launch", "--no-multicast"], capture_output=True, text=True, timeout=30, env=dict(os.environ, BRACO_FORMAT="xml"))
    assert bad.returncode != 0
    assert "environment variable BRACO_FORMAT: unknown format `xml`: use `postcard` or `json`" in bad.stderr, bad.stderr
