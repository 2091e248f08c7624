"""The UR5 driven from Python: `move_to.py` on the built-in UR5 (the closed form of the
three-parallel-axes family) moves no joint more than the least motion any IK branch needs,
as `braco ik --from` computes it from where the arm was."""

import json
import subprocess

import pytest

from _common import BRACO, run_example
from conftest import flags, launched  # noqa: E402

# The tool in front of the base, about 0.3 m from the target: a small move reaches it.
REST = [3.0, -1.2, 1.4, -1.8, -1.57, 0.0]


@pytest.fixture(scope="module")
def ur5(tmp_path_factory):
    launch = tmp_path_factory.mktemp("ur5") / "ur5.launch.yaml"
    launch.write_text("robot: ur5\nnodes:\n  - name: sim\n    node: sim\n"
                      f"    params: {{mode: realtime, initial: {json.dumps(REST)}}}\n"
                      "  - name: controller_manager\n    node: controller_manager\n  - name: kinematics\n    node: kinematics\n")
    with launched(launch) as (endpoint, _):
        yield flags(endpoint)


def test_a_position_goal_on_the_ur5_moves_no_joint_more_than_it_must(ur5):
    _, [before] = run_example("watch_joints.py", "--namespace", "ur5", "--count", "1", "--json", *ur5)
    start = before["position"]
    r, [result] = run_example("move_to.py", 0.4, 0.2, 0.3, "--namespace", "ur5", "--timeout", "60", *ur5)
    assert r.returncode == 0 and result["status"] == "succeeded", r.stdout + r.stderr
    ik = subprocess.run([BRACO, "ik", "ur5", "0.4", "0.2", "0.3", f"--from={','.join(map(str, start))}", "--json"],
                        capture_output=True, text=True, timeout=60)
    assert ik.returncode == 0, ik.stderr
    least = json.loads(ik.stdout)
    assert least["solver"] == "closed_form" and len(least["solutions"]) >= 2, least
    moved = [abs(a - b) for a, b in zip(result["commanded"], start)]
    need = [abs(a - b) for a, b in zip(least["solutions"][0], start)]
    assert max(moved) <= max(need) + 0.02, f"moved {moved}, the least motion needs {need}"
    assert max(moved) < 1.0, f"a joint swung {max(moved):.2f} rad for a target 0.3 m away: {moved}"
    assert result["position_error"] < 1e-3
