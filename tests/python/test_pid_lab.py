"""The PID lab: `braco grade pid GAINS.yaml --spec …` runs the arm with a student's gains (the
ROS controller YAML the paper's project uses), steps each joint from where it rests, and
judges the controller manager's step responses: each figure met, or missed by how much.
The simulator runs in lockstep, so the same gains give the same figures at any load (to the
simulated millisecond the step lands on)."""

import json
import re
import subprocess

from _common import BRACO, ROOT

DEFAULTS = (ROOT / "config" / "arm_model_control.yaml").read_text()


def gains(tmp_path, pid, name="gains.yaml"):
    """The built-in arm's controller file with every joint's `pid:` replaced by `pid`."""
    f = tmp_path / name
    f.write_text(DEFAULTS.replace("pid: {p: 100.0, i: 0.01, d: 10.0}", pid))
    return f


def grade(*args):
    r = subprocess.run([BRACO, "grade", "pid", *map(str, args)], capture_output=True, text=True, timeout=600)
    return r


def test_tuned_gains_meet_every_figure_and_the_report_says_each(tmp_path):
    # P against the 3 m arm's weight, D to damp it, I with its clamp (without `i_clamp` the
    # integral does nothing, as in ROS) to take the last of the error away.
    f = gains(tmp_path, "pid: {p: 8000.0, i: 2000.0, d: 1500.0, i_clamp: 1000.0}")
    r = grade(f, "--step", "0.2", "--spec", "overshoot=10%,settling=8s,error=0.01", "--json")
    assert r.returncode == 0, r.stdout + r.stderr
    report = json.loads(r.stdout)
    assert [j["joint"] for j in report["joints"]] == ["base_to_00", "00_to_01", "01_to_02"]
    for j in report["joints"]:
        assert [c["figure"] for c in j["checks"]] == ["overshoot", "settling", "error"]
        assert all(c["met"] for c in j["checks"]), j
        # From the joint as it rests when the step is sent (the grader reads it just before).
        assert abs(j["response"]["to"] - j["response"]["from"] - 0.2) < 1e-3 and j["response"]["settled"]
    assert report["grader_time"] > 0


def test_the_papers_gains_miss_by_how_much_and_a_joint_that_never_settles_is_named(tmp_path):
    r = grade(ROOT / "config" / "arm_model_control.yaml", "--spec", "overshoot=5%,settling=0.5s,error=0.01")
    assert r.returncode == 1, r.stdout + r.stderr
    assert re.search(r"MISS overshoot +[\d.]+ % against at most 5 %: [\d.]+ % over", r.stdout), r.stdout
    assert "never settled within the 2 % band, against at most 0.5 s" in r.stdout, r.stdout
    assert re.search(r"score: \d+ % of the figures met", r.stdout), r.stdout


def test_the_same_gains_give_the_same_figures(tmp_path):
    # The step lands on whichever simulated millisecond the command reaches, from the joint as
    # it rests then: the figures agree to that millisecond.
    f = gains(tmp_path, "pid: {p: 5000.0, i: 1000.0, d: 800.0, i_clamp: 800.0}")
    runs = [json.loads(grade(f, "--step", "0.2", "--spec", "overshoot=50%", "--json").stdout) for _ in range(2)]
    for a, b in zip(runs[0]["joints"], runs[1]["joints"]):
        ra, rb = a["response"], b["response"]
        assert abs(ra["overshoot"] - rb["overshoot"]) < 0.05, (ra, rb)
        assert abs(ra["settling_time"] - rb["settling_time"]) <= 0.0021, (ra, rb)
        assert abs(ra["steady_state_error"] - rb["steady_state_error"]) < 1e-4, (ra, rb)


def test_a_wrong_joint_a_bad_spec_and_no_gains_are_named(tmp_path):
    f = tmp_path / "typo.yaml"
    f.write_text(DEFAULTS.replace("joint: 00_to_01", "joint: shoulder"))
    r = grade(f, "--spec", "overshoot=5%")
    assert r.returncode != 0 and "joint2_position_controller" in r.stderr and "`shoulder`" in r.stderr, r.stderr
    assert "base_to_00" in r.stderr, "the robot's joints are listed"
    r = grade(ROOT / "config" / "arm_model_control.yaml", "--spec", "overshoot=5%,settle=1s")
    assert r.returncode != 0 and "settle=1s" in r.stderr and "not a figure braco measures" in r.stderr, r.stderr
    r = subprocess.run([BRACO, "grade", "pid", "--spec", "overshoot=5%"], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "needs the gains" in r.stderr, r.stderr


def test_a_class_s_gains_are_graded_into_its_history_and_its_report(tmp_path):
    # A classroom folder as `braco classroom init` makes it (no network needed: the PID lab
    # runs the arm in the grader), and the gains the teacher collected in DIR/pid/.
    (tmp_path / "roster.txt").write_text("alice\nbob\ncarol\n")
    r = subprocess.run([BRACO, "classroom", "init", "--roster", tmp_path / "roster.txt", "--out", tmp_path / "lab", "--plain"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lab = tmp_path / "lab"
    (lab / "pid").mkdir()
    gains(lab / "pid", "pid: {p: 8000.0, i: 2000.0, d: 1500.0, i_clamp: 1000.0}", "alice.yaml")
    (lab / "pid" / "bob.yaml").write_text(DEFAULTS)
    r = grade("--class", lab, "--step", "0.2", "--spec", "overshoot=10%,settling=8s,error=0.01")
    assert r.returncode == 0, r.stdout + r.stderr
    assert re.search(r"alice +100 % +none", r.stdout), r.stdout
    assert re.search(r"carol +0 % +no gains file .*pid/carol\.yaml", r.stdout), r.stdout
    run = json.loads((lab / "history.jsonl").read_text().splitlines()[-1])
    assert run["kind"] == "pid" and run["cases"] == 3
    by = {s["student"]: s for s in run["students"]}
    assert by["alice"]["categories"] == {"overshoot": [3, 3], "settling": [3, 3], "error": [3, 3]}
    # The paper's gains (p 100 on a 3 m arm) miss: named figure by figure, in how many joints.
    assert by["bob"]["score"] < 100 and by["bob"]["findings"], by["bob"]
    assert all(f.endswith(" missed") for f in by["bob"]["findings"])
    assert "no gains file" in by["carol"]["error"]
    assert (lab / "grades-pid.csv").read_text().startswith("student,score,figures_met,figures,missed,error\n")
    r = subprocess.run([BRACO, "grade", "report", lab], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    page = (lab / "report.html").read_text()
    assert "pid" in page and "overshoot missed" in page, page[:2000]
