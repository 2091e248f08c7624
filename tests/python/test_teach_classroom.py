"""The teach page in a classroom: through one router with the classroom's access control,
alice's page drives alice's arm only; the teacher's page lists every student's arm and opens
each read-only. Chromium (Debian's) driven by Playwright, as in test_teach.py.
"""

import json
import pathlib
import shutil
import subprocess
import tempfile
import threading
import urllib.error
import urllib.request

import pytest
import zenoh

from _common import BRACO, Process, free_port  # noqa: E402
from conftest import BROWSER_TESTS as pytestmark  # noqa: E402,F401 (the module's marks)
from test_teach import OFF, TOKEN, click_slider_at, live, page_ports  # noqa: E402
import braco_msgs  # noqa: E402


@pytest.fixture(scope="module")
def room():
    configs = pathlib.Path(tempfile.mkdtemp())
    (configs / "roster.txt").write_text("alice\nbob\n")
    port = free_port()
    r = subprocess.run([BRACO, "classroom", "init", "--roster", configs / "roster.txt", "--out", configs,
                        "--listen", f"tls/127.0.0.1:{port}", "--router-host", "127.0.0.1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    alice_port, teacher_port = page_ports(), page_ports()
    procs = []
    try:
        procs.append(Process([BRACO, "router", "--config", configs / "router.json5"], name="braco router"))
        procs[-1].wait_for("listening on")
        procs.append(Process([BRACO, "teach", "--config", configs / "alice.json5", "--prefix", "lab/alice", "--port", alice_port,
                             "--token", TOKEN], name="alice's teach"))
        procs.append(Process([BRACO, "launch", "--config", configs / "bob.json5", "--prefix", "lab/bob"], name="bob's launch"))
        for p in procs[1:]:
            p.wait_for("Ctrl-C stops.")
        procs.append(Process([BRACO, "teach", "--classroom", configs, "--port", teacher_port, "--token", TOKEN], name="the teacher's teach"))
        procs[-1].wait_for("Ctrl-C stops.")
        teacher = zenoh.open(zenoh.Config.from_file(str(configs / "teacher.json5")))
        try:
            yield {"alice": f"http://127.0.0.1:{alice_port}/", "teacher": f"http://127.0.0.1:{teacher_port}/", "session": teacher,
                   "procs": {"alice": procs[1], "bob": procs[2]}, "configs": configs}
        finally:
            teacher.close()
    finally:
        for p in reversed(procs):
            p.stop()
        shutil.rmtree(configs, ignore_errors=True)


def latest(session, key, pred, timeout=60):
    """The first JointState on `key` (heard by the teacher) for which `pred` holds."""
    found, came = [], threading.Event()

    def on(sample):
        m = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "JointState")
        if pred(m):
            found.append(m)
            came.set()

    sub = session.declare_subscriber(key, on)
    try:
        assert came.wait(timeout), f"no joint state on {key} as expected within {timeout} s"
        return found[0]
    finally:
        sub.undeclare()


def test_alices_page_drives_alices_arm_and_no_other(room, browser):
    pg = browser.new_page()
    try:
        pg.goto(room["alice"] + OFF)
        live(pg)
        assert pg.locator("#namespace").text_content() == "lab/alice/arm_model"
        value = click_slider_at(pg, "#joint-0", 0.8)
        latest(room["session"], "lab/alice/arm_model/joint_states", lambda m: abs(m["position"][m["name"].index("base_to_00")] - value) < 5e-3)
        # The page serves alice's arm only; bob's is not hers to open.
        r = pg.request.get(room["alice"] + "api/robot?ns=lab/bob/arm_model")
        assert r.status == 404 and "no arm `lab/bob/arm_model`" in r.json()["error"], r.text()
        # Her emergency stop is her arm's own (lab/estop is the teacher's): hers holds, bob's is untouched.
        alice, bob = room["procs"]["alice"], room["procs"]["bob"]
        mark = len(alice.lines)
        pg.click("#estop")
        pg.wait_for_function("document.getElementById('estop').classList.contains('engaged')")
        alice.wait_for("emergency stop: every joint holds", start=mark)
        pg.click("#estop")
        pg.wait_for_function("!document.getElementById('estop').classList.contains('engaged')")
        alice.wait_for("emergency stop released", start=mark)
        assert "emergency stop" not in bob.output, bob.output
    finally:
        pg.close()


def test_the_teachers_page_lists_every_arm_and_opens_each_read_only(room, browser):
    pg = browser.new_page()
    try:
        pg.goto(room["teacher"] + OFF)
        pg.wait_for_function("document.querySelectorAll('#arm-list tr.arm').length === 2")
        pg.wait_for_function("[...document.querySelectorAll('#arm-list tr.arm')].every(r => r.children[1].textContent === 'yes')", timeout=60000)
        rows = pg.locator("#arm-list tr.arm")
        assert [rows.nth(i).locator("td").first.text_content() for i in range(2)] == ["lab/alice/arm_model", "lab/bob/arm_model"]
        rows.nth(1).locator("a").click()
        live(pg)
        assert pg.locator("#namespace").text_content() == "lab/bob/arm_model"
        assert pg.locator("#readonly").is_visible()
        assert pg.locator("#joint-0").is_disabled() and pg.locator("#estop").is_disabled()
        r = pg.request.post(room["teacher"] + "api/joint?ns=lab/bob/arm_model", data={"name": "base_to_00", "position": 0.5})
        assert r.status == 403 and "read-only" in r.json()["error"], r.text()
    finally:
        pg.close()


def test_the_teachers_page_links_the_class_report_to_the_token_holder_only(room, browser):
    pg = browser.new_page()
    try:
        pg.goto(room["teacher"] + OFF)
        pg.wait_for_function("document.getElementById('status').textContent === 'live'")
        assert not pg.locator("#report-link").is_visible(), "no report before the class is graded"
        # Both arms run braco's own kinematics: a real grading of the class, then its page.
        r = subprocess.run([BRACO, "grade", "fk", "--class", room["configs"], "--cases", "2", "--timeout", "30"],
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stdout + r.stderr
        r = subprocess.run([BRACO, "grade", "report", room["configs"]], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        pg.wait_for_selector("#report-link:not(.hidden)", timeout=30_000)
        pg.click("#report-link a")
        pg.wait_for_selector("h1")
        assert pg.locator("h1").text_content() == "What the class learned"
        assert pg.locator("section#fk svg.chart rect").count() >= 2
    finally:
        pg.close()
    # Without the page's token, nothing.
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(room["teacher"] + "api/report", timeout=30)
    assert refused.value.code == 401
