"""The classroom gradebook across Linux network namespaces: a router host and two student
hosts, each student running the arm without braco's kinematics node and a FK node of their
own; the teacher grades the whole class through the router with the teacher's credentials.
The configurations come from `braco classroom init`, the access rules are Zenoh's.

Needs root (CI runs as root) and iproute2; the namespaces are made and removed here.
"""

import csv
import json
import subprocess
import sys

import pytest

from _common import BRACO, Process
from _netns import classroom
from test_assignment import fk_solution, new_node
from conftest import BROWSER_TESTS  # noqa: F401 (the browser fixture's requirements)

HOSTS = {"router": "10.78.0.1", "alice": "10.78.0.2", "bob": "10.78.0.3"}


@pytest.fixture(scope="module")
def lab():
    with classroom("g", HOSTS, "alice\nbob\ncarol\n") as lab:
        configs = lab.configs
        # alice's FK is right; bob's has the sign of his second joint flipped; carol has no PC.
        nodes = {"alice": new_node(configs, "fk", fk_solution(), name="alice_fk"),
                 "bob": new_node(configs, "fk", fk_solution(sign=-1), name="bob_fk")}
        for s in nodes:
            lab.start(s, s, "launch", "--without", "kinematics", "--config", configs / f"{s}.json5", "--prefix", f"lab/{s}")
        for s, folder in nodes.items():
            lab.procs[s].wait_for("Ctrl-C stops.")
            cmd = lab.net.run_in(s, sys.executable, str(folder / "fk_node.py"), "--config", str(configs / f"{s}.json5"),
                                 "--namespace", f"lab/{s}/arm_model")
            lab.procs[f"{s}_fk"] = Process(cmd, name=f"{s}_fk")
            lab.procs[f"{s}_fk"].wait_for("fk node ready")
        yield lab


def test_the_teacher_grades_the_whole_class_through_the_router(lab):
    r = subprocess.run(lab.net.run_in("router", BRACO, "grade", "fk", "--class", str(lab.configs), "--cases", "4", "--json",
                                      "--timeout", "30"), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-4000:] + lab.log("alice_fk")
    rows = {row["student"]: row for row in json.loads(r.stdout)}
    assert set(rows) == {"alice", "bob", "carol"}
    assert rows["alice"]["score"] == 100.0, rows["alice"]
    assert 0 < rows["bob"]["score"] < 100.0
    bob = {f["problem"] for c in rows["bob"]["report"]["cases"] for f in c["findings"]}
    assert "wrong_sign" in bob, rows["bob"]
    assert rows["carol"]["score"] == 0.0 and "nothing subscribes to lab/carol/arm_model/fk/goal" in rows["carol"]["error"]
    with open(lab.configs / "grades-fk.csv") as f:
        table = {row["student"]: row for row in csv.DictReader(f)}
    assert float(table["alice"]["score"]) == 100.0 and float(table["bob"]["score"]) < 100.0
    assert table["carol"]["error"]


def grade_class(lab):
    r = subprocess.run(lab.net.run_in("router", BRACO, "grade", "fk", "--class", str(lab.configs), "--cases", "4", "--timeout", "30"),
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-4000:]
    return r.stdout


def test_every_class_run_is_kept_and_the_report_page_shows_what_the_class_learned(lab, browser):
    out = grade_class(lab)
    assert "history.jsonl" in out and "braco grade report" in out, out
    history = lab.configs / "history.jsonl"
    while len(history.read_text().splitlines()) < 2:
        grade_class(lab)
    runs = [json.loads(line) for line in history.read_text().splitlines()]
    assert {s["student"] for s in runs[-1]["students"]} == {"alice", "bob", "carol"}
    r = subprocess.run([BRACO, "grade", "report", str(lab.configs)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    page, table = lab.configs / "report.html", lab.configs / "report.csv"
    with open(table) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * len(runs) and {r["student"] for r in rows} == {"alice", "bob", "carol"}
    assert all(float(r["score"]) == 100.0 for r in rows if r["student"] == "alice")

    pg = browser.new_page()
    try:
        pg.goto(page.as_uri())
        assert pg.locator("h1").text_content() == "What the class learned"
        fk = pg.locator("section#fk")
        # A bar per student, a bar per category, a line per student over the runs.
        assert fk.locator("svg.chart").first.locator("rect").count() == 3
        assert fk.locator("svg.progress polyline").count() == 3
        findings = {tr.locator("td").nth(0).text_content(): tr.locator("td").nth(1).text_content()
                    for tr in fk.locator("table.findings tr").all()[1:]}
        assert findings.get("a sign on one joint") == "1 student", findings
        assert findings.get("no node running") == "1 student", findings
        changes = fk.locator("table.changes tr")
        assert changes.count() == 4 and changes.nth(0).locator("th").count() == len(runs) + 2
        shot = pg.screenshot(full_page=True)
        assert len(shot) > 10_000
    finally:
        pg.close()


def test_a_student_cannot_grade_another_students_node(lab):
    # bob's credentials give him no way to send goals to alice's node: nothing subscribes,
    # as far as his session can tell.
    r = subprocess.run(lab.net.run_in("bob", BRACO, "grade", "fk", "--namespace", "lab/alice/arm_model", "--cases", "1",
                                      "--config", str(lab.configs / "bob.json5")), capture_output=True, text=True, timeout=120)
    assert r.returncode != 0
    assert "nothing subscribes to lab/alice/arm_model/fk/goal" in r.stderr + r.stdout, r.stderr
