"""The trajectory controller of `config/trajectory.launch.yaml`, driven by a plain
eclipse-zenoh script (examples/python/follow_trajectory.py) and by raw JSON."""

import json
import subprocess
import sys
import threading

import pytest
import zenoh

from _common import EXAMPLES, ROOT, client_config, wait_for_subscriber  # noqa: E402
from conftest import flags, launched  # noqa: E402
import braco_msgs  # noqa: E402


@pytest.fixture(scope="module")
def demo():
    with launched(ROOT / "config" / "trajectory.launch.yaml") as (endpoint, launch):
        yield endpoint
        code = launch.stop()
    assert code == 0, launch.output


def test_the_example_trajectory_ends_at_its_last_point(demo):
    r = subprocess.run([sys.executable, str(EXAMPLES / "follow_trajectory.py"), "--connect", demo, "--no-multicast"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    result = json.loads([l for l in r.stdout.splitlines() if l.startswith("{")][0])
    assert result["status"] == "succeeded"
    assert all(abs(m - g) < 2e-3 for m, g in zip(result["measured"], [0.8, 0.9, 0.2])), result


def test_a_trajectory_whose_times_go_back_is_rejected_with_the_point(demo):
    bad = {"joint_names": ["base_to_00", "00_to_01", "01_to_02"],
           "points": [{"positions": [0.1, 0.5, 0.3], "time_from_start": 2.0}, {"positions": [0.2, 0.5, 0.3], "time_from_start": 1.0}]}
    got, done = {}, threading.Event()

    def on_result(sample):
        got.update(braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "MotionResult"))
        done.set()

    with zenoh.open(client_config(demo)) as s:
        s.declare_subscriber("arm_model/arm_controller/result", on_result)
        p = s.declare_publisher("arm_model/arm_controller/command", encoding=zenoh.Encoding.APPLICATION_JSON)
        wait_for_subscriber(p, "the trajectory controller")
        p.put(json.dumps(bad))
        assert done.wait(20), "no result"
    assert got["status"] == "rejected"
    assert "point 1" in got["message"] and "must increase" in got["message"], got


def test_the_logger_shows_the_trajectorys_result_and_the_path():
    import pathlib
    import tempfile

    from test_logger import read_rrd

    rrd = pathlib.Path(tempfile.mkdtemp()) / "trajectory.rrd"
    with launched(ROOT / "config" / "trajectory.launch.yaml", "--save", rrd) as (endpoint, launch):
        r = subprocess.run([sys.executable, str(EXAMPLES / "follow_trajectory.py"), *flags(endpoint)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stdout + r.stderr
        assert launch.stop() == 0, launch.output
    entities = read_rrd(rrd)
    texts = [t for row in entities["/arm_model/log"] for t in (row.get("TextLog:text") or [])]
    assert any("trajectory of arm_controller: Succeeded" in t for t in texts), texts
    # The desired positions along the spline are plotted as the joints' setpoints.
    setpoints = [row["Scalars:scalars"][0] for row in entities["/arm_model/joints/setpoint/00_to_01"]]
    assert any(0.35 < v < 0.85 for v in setpoints) and abs(setpoints[-1] - 0.9) < 1e-9, setpoints[-5:]
    strips = [row["LineStrips3D:strips"] for row in entities["/arm_model/ee/path"] if row.get("LineStrips3D:strips")]
    assert strips and len(strips[-1][0]) > 50, "the path of the trajectory is missing"
