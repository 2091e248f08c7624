"""The teach page of `braco teach`, driven in a real headless Chromium (Debian's package) by
Playwright, while a plain eclipse-zenoh session watches the arm's keys: what the page does
must show on `P/joint_states`, as a script's would.

tests/run.sh installs Chromium and Playwright; without them these tests skip, saying which
is missing.
"""

import io
import json
import math
import os
import pathlib
import shutil
import socket
import tempfile
import threading
import time

import pytest
import zenoh
from PIL import Image  # a dependency of rerun-sdk

from _common import BRACO, ROOT, Process, client_config, free_port, wait_for_subscriber  # noqa: E402
import braco_msgs  # noqa: E402

from conftest import BROWSER_TESTS as pytestmark  # noqa: E402,F401 (the module's marks)
NAMES = ["base_to_00", "00_to_01", "01_to_02"]
UR5 = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
# Where the 3D-view test leaves its screenshot: a temporary folder, so that a test run leaves
# the checkout as it was; BRACO_SCREENSHOTS=docs/img renews the README's picture.
SHOTS = pathlib.Path(os.environ.get("BRACO_SCREENSHOTS") or tempfile.mkdtemp(prefix="braco-shots-"))
# The page without its 3D view: rendered in software, the viewer takes most of a core, and
# only the test of the view needs it.
# One token for the module's pages (`--token`): a braco restarted on the same port keeps it,
# so a page open before the restart reconnects by itself. Without `--token`, every start
# makes a new one and prints it in the URL (test_the_page_is_only_for_whoever_has_its_url).
TOKEN = "test-token-0123456789abcdef"
ON = f"?token={TOKEN}"
OFF = f"?token={TOKEN}&viewer=off"


def page_ports():
    """A free port whose next port is free too (the page, and the 3D view's recording)."""
    for _ in range(50):
        port = free_port()
        try:
            with socket.socket() as s:
                s.bind(("127.0.0.1", port + 1))
            return port
        except OSError:
            continue
    raise AssertionError("no two free consecutive ports")


class Arm:
    """The arm's keys, as a script sees them: the latest joint states, goals and results."""

    def __init__(self, session, ns="arm_model", names=NAMES):
        self.ns, self.session, self.names = ns, session, names
        self.latest, self.goals, self.results = None, [], []
        self.came = threading.Condition()
        session.declare_subscriber(f"{ns}/joint_states", self._on(lambda m: setattr(self, "latest", m), "JointState"))
        session.declare_subscriber(f"{ns}/fk/goal", self._on(self.goals.append, "JointGoal"))
        session.declare_subscriber(f"{ns}/fk/result", self._on(self.results.append, "MotionResult"))

    def _on(self, keep, kind):
        def on(sample):
            msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), kind)
            with self.came:
                keep(msg)
                self.came.notify_all()
        return on

    def wait(self, what, pred, timeout=60):
        with self.came:
            assert self.came.wait_for(pred, timeout=timeout), f"{what} within {timeout} s; last joint states: {self.latest}"

    def joints(self):
        self.wait("a joint state", lambda: self.latest is not None)
        return [self.latest["position"][self.latest["name"].index(n)] for n in self.names]

    def reaches(self, q, tol=2e-3, timeout=60):
        self.wait(f"the arm at {q}", lambda: self.latest is not None and all(
            abs(self.latest["position"][self.latest["name"].index(n)] - v) < tol for n, v in zip(self.names, q)), timeout)

    def at_rest(self, timeout=60):
        self.wait("the arm at rest", lambda: self.latest is not None and max(map(abs, self.latest["velocity"])) < 5e-3, timeout)


def start_teach(port, zport, robot="arm_model", token=TOKEN):
    extra = ["--token", token] if token else []
    proc = Process([BRACO, "teach", robot, "--port", port, "--listen", f"tcp/127.0.0.1:{zport}", "--no-multicast", *extra],
                   name=f"braco teach {robot}")
    proc.wait_for("Ctrl-C stops.")
    return proc


@pytest.fixture(scope="module")
def teach():
    zport, port = free_port(), page_ports()
    procs = [start_teach(port, zport)]
    session = zenoh.open(client_config(f"tcp/127.0.0.1:{zport}"))
    try:
        yield {"url": f"http://127.0.0.1:{port}/", "port": port, "zport": zport, "procs": procs, "arm": Arm(session), "session": session}
    finally:
        session.close()
        for p in procs:
            p.stop()



def open_page(browser, url):
    """A new browser context at 1400 × 900 with the page at `url`, live; the page's
    `requests` lists every URL it asked for."""
    ctx = browser.new_context(viewport={"width": 1400, "height": 900})
    pg = ctx.new_page()
    pg.requests = []
    pg.on("request", lambda r: pg.requests.append(r.url))
    pg.goto(url)
    live(pg)
    return ctx, pg


@pytest.fixture
def page(browser, teach):
    ctx, pg = open_page(browser, teach["url"] + OFF)
    try:
        yield pg
    finally:
        # Whatever a failed test left engaged, the next one starts with the arm free.
        pg.request.post(teach["url"] + "api/estop", data={"engaged": False})
        ctx.close()


def live(pg, timeout=60):
    pg.wait_for_function("document.getElementById('status').textContent === 'live'", timeout=timeout * 1000)


def message(pg):
    return pg.locator("#message").text_content()


def click_slider_at(pg, selector, fraction):
    """Clicks a slider's track at `fraction` of its width, as a user would; its value then."""
    box = pg.locator(selector).bounding_box()
    pg.mouse.click(box["x"] + fraction * box["width"], box["y"] + box["height"] / 2)
    return float(pg.locator(selector).input_value())


def test_a_slider_moves_its_joint_through_its_controller(page, teach):
    arm = teach["arm"]
    arm.at_rest()
    value = click_slider_at(page, "#joint-0", 0.7)
    assert 0.5 < value < 1.8, value  # 70 % of [-3.14, 3.14]
    page.wait_for_function("document.getElementById('message').textContent.includes('joint1_position_controller/command')")
    q = arm.joints()
    arm.reaches([value, q[1], q[2]], tol=5e-3)
    # The page shows the measured angle in rad and degrees.
    page.wait_for_function(f"document.getElementById('measured-0').textContent.startsWith('{value:.2f}'.slice(0, 3))")
    assert "°" in page.locator("#measured-0").text_content()


def test_a_typed_cartesian_target_lists_every_branch_each_checked_by_fk_and_moves_the_arm_to_the_one_chosen(page, teach):
    arm = teach["arm"]
    # FK of (0.4, 0.5, -0.7) (braco fk arm_model 0.4 0.5 -0.7): reachable, with all four branches.
    for axis, v in zip("xyz", (0.295191, 0.124805, 3.061636)):
        page.fill(f"#target-{axis}", str(v))
    with page.expect_response(lambda r: "api/solve" in r.url) as response:
        page.click("#solve")
    solutions = response.value.json()["solutions"]
    assert len(solutions) >= 2, solutions
    assert all(s["fk_error"] < 1e-4 for s in solutions), solutions
    rows = page.locator("#branches tr.branch")
    assert rows.count() == len(solutions)
    assert "mm" in rows.nth(0).text_content()
    # The second branch, not the nearest: the arm goes where that branch says.
    chosen = solutions[1]["position"]
    rows.nth(1).locator("button.branch-move").click()
    arm.reaches(chosen, tol=3e-3)
    arm.wait("the branch's fk/result", lambda: any(r["id"].startswith("teach-branch") and r["status"] == "succeeded" for r in arm.results))
    page.wait_for_function("document.getElementById('result').textContent.includes('succeeded')")


def test_an_out_of_limit_value_and_an_unreachable_target_get_a_message_and_the_arm_holds(page, teach):
    arm = teach["arm"]
    arm.at_rest()
    before, goals = arm.joints(), len(arm.goals)
    page.fill("#value-1", "5")  # 00_to_01 is limited to [-1.57, 1.57] rad
    page.click("#go")
    page.wait_for_function("document.getElementById('message').classList.contains('error')")
    assert "00_to_01" in message(page) and "outside" in message(page) and "nothing was sent" in message(page)
    page.fill("#value-1", "")
    # What a page that skipped its own check would send is refused by braco too.
    r = page.request.post(teach["url"] + "api/joint", data={"name": "00_to_01", "position": 5.0})
    assert r.status == 400 and "outside its limits" in r.json()["error"], r.text()
    r = page.request.post(teach["url"] + "api/joint", data={"name": "elbow", "position": 0.1})
    assert r.status == 400 and "no joint `elbow`" in r.json()["error"], r.text()
    for axis, v in zip("xyz", (9.0, 0.0, 1.0)):
        page.fill(f"#target-{axis}", str(v))
    page.click("#solve")
    page.wait_for_function("document.getElementById('message').textContent.includes('no IK solution')")
    assert len(arm.goals) == goals, "something was sent"
    assert all(abs(a - b) < 2e-3 for a, b in zip(arm.joints(), before))


def test_the_emergency_stop_holds_the_arm_mid_move_and_refuses_commands_until_released(page, teach):
    arm = teach["arm"]
    arm.at_rest()
    start = arm.joints()
    # Joint 0 across most of its range: a move of over a second at its velocity limit.
    far = [-2.8 if start[0] > 0 else 2.8, 0.2, -0.4]
    for i, v in enumerate(far):
        page.fill(f"#value-{i}", str(v))
    page.click("#go")
    # Mid-move: joint 0 on its way.
    arm.wait("the move under way", lambda: abs(arm.latest["velocity"][arm.latest["name"].index(NAMES[0])]) > 0.05, timeout=30)
    page.click("#estop")
    page.wait_for_function("document.getElementById('estop').classList.contains('engaged')")
    arm.at_rest(timeout=60)
    held = arm.joints()
    assert abs(held[0] - far[0]) > 0.05, f"the arm went on to the goal: {held}"
    # A slider is refused while stopped, with the reason on the page.
    click_slider_at(page, "#joint-2", 0.2)
    page.wait_for_function("document.getElementById('message').textContent.includes('emergency stop is engaged')")
    stamp = arm.latest["stamp"]
    arm.wait("a second of joint states", lambda: arm.latest["stamp"] > stamp + 1.0)
    assert all(abs(a - b) < 2e-3 for a, b in zip(arm.joints(), held)), (held, arm.joints())
    page.click("#estop")
    page.wait_for_function("!document.getElementById('estop').classList.contains('engaged')")
    page.click("#home")
    arm.reaches([0.0, 0.0, 0.0], tol=3e-3)
    for i in range(3):
        page.fill(f"#value-{i}", "")


def test_a_script_and_the_page_drive_the_same_arm_side_by_side_and_two_tabs_know_of_each_other(page, browser, teach):
    arm = teach["arm"]
    other = browser.new_page()
    try:
        other.goto(teach["url"] + OFF)
        live(other)
        page.wait_for_function("document.getElementById('pages').textContent.startsWith('2 pages')")
        pub = teach["session"].declare_publisher("arm_model/fk/goal", encoding=zenoh.Encoding.APPLICATION_JSON)
        wait_for_subscriber(pub, "the kinematics node")
        pub.put(json.dumps({"id": "from-a-script", "position": [0.2, 0.3, 0.4]}))
        # Both tabs show the script's goal, then its result, and the arm's new angles.
        for pg in (page, other):
            pg.wait_for_function("document.getElementById('goal').textContent.includes('from-a-script')")
            pg.wait_for_function("document.getElementById('result').textContent.includes('from-a-script: succeeded')", timeout=60000)
        arm.reaches([0.2, 0.3, 0.4])
    finally:
        other.close()
    page.wait_for_function("document.getElementById('pages').classList.contains('hidden')", timeout=20000)


def test_a_tab_closed_mid_move_leaves_the_arm_to_finish_it(browser, teach):
    arm = teach["arm"]
    arm.at_rest()
    pg = browser.new_page()
    pg.goto(teach["url"] + OFF)
    live(pg)
    for i, v in enumerate([-0.6, 0.4, 0.5]):
        pg.fill(f"#value-{i}", str(v))
    pg.click("#go")
    arm.wait("the page's goal", lambda: any(g["position"] == [-0.6, 0.4, 0.5] for g in arm.goals))
    pg.close()
    arm.reaches([-0.6, 0.4, 0.5])
    arm.at_rest()


def test_the_page_shows_the_arm_in_the_3d_view_and_asks_nothing_of_any_other_machine(browser, teach):
    ctx, page = open_page(browser, teach["url"] + ON)
    frame = page.frame_locator("#viewer")
    # rerun's web viewer starts (its canvas), and reads the recording through the page, which
    # passes it on from the logger's gRPC server (on loopback).
    frame.locator("canvas").wait_for(state="visible", timeout=180000)
    grpc = f":{teach['port']}/rerun.sdk_comms.v1alpha1.MessageProxyService/ReadMessages"
    if not any(grpc in r for r in page.requests):
        page.wait_for_event("request", lambda r: grpc in r.url, timeout=180000)
    # Look until the arm is drawn (a software-rendered viewer takes seconds per frame on a busy
    # machine): the orange of arm_model's link_00 (rgba 0.9 0.45 0.1) and the yellow of its
    # last link (the tip, which ran off the top of the view before the eye framed the arm).
    SHOTS.mkdir(parents=True, exist_ok=True)
    deadline = time.monotonic() + 180
    while True:
        page.screenshot(path=str(SHOTS / "teach.png"))
        view = Image.open(io.BytesIO(page.locator("#viewer").screenshot())).convert("RGB")
        # The 3D view: the viewer's left three fifths, below its top bar.
        w, h = view.size
        arm = view.crop((0, int(0.08 * h), int(0.58 * w), int(0.95 * h)))
        pixels = list(arm.get_flattened_data())
        orange = sum(1 for r, g, b in pixels if r > 150 and 0.35 * r < g < 0.65 * r and b < 0.3 * r)
        tip = [i // arm.size[0] for i, (r, g, b) in enumerate(pixels) if r > 170 and g > 0.8 * r and b < 0.35 * r]
        if (orange > 500 and len(tip) > 300) or time.monotonic() > deadline:
            break
        page.wait_for_timeout(1000)  # the next frame
    assert orange > 500, f"the arm is not in the 3D view ({orange} orange pixels); see {SHOTS / 'teach.png'}"
    # The whole arm is in view: its tip is drawn, clear of the view's top edge.
    assert len(tip) > 300 and min(tip) > 10, f"the tip is off the view ({len(tip)} yellow pixels, top row {min(tip, default=None)}); see {SHOTS / 'teach.png'}"
    hosts = {r.split("/")[2].split(":")[0] for r in page.requests if r.startswith("http")}
    assert hosts == {"127.0.0.1"}, sorted(r for r in page.requests if "127.0.0.1" not in r)
    ctx.close()


def test_a_reload_and_a_restart_of_braco_reconnect_the_page_by_itself(browser, teach):
    pg = browser.new_page()
    try:
        pg.goto(teach["url"] + OFF)
        live(pg)
        pg.reload()
        live(pg)
        # braco itself restarts on the same port: the page says it lost it, then comes back.
        teach["procs"][-1].stop()
        pg.wait_for_function("document.getElementById('status').textContent.includes('reconnecting')", timeout=30000)
        teach["procs"].append(start_teach(teach["port"], teach["zport"]))
        live(pg, timeout=60)
        pg.wait_for_function("document.getElementById('message').textContent.includes('reconnected')")
    finally:
        pg.close()


def test_a_six_dof_arm_takes_an_orientation_lists_every_closed_form_branch_and_moves_to_the_one_chosen(browser):
    # FK of q below (braco fk ur5 0.3 -1.0 1.2 -0.5 0.4 0.2): the pose, with its roll, pitch, yaw.
    q = [0.3, -1.0, 1.2, -0.5, 0.4, 0.2]
    position, rpy = (-0.587948, -0.375474, 0.287905), (1.455115, 0.077047, -0.092816)
    zport, port = free_port(), page_ports()
    # Lockstep: a busy machine slows the arm down instead of letting six joints' controllers
    # fall behind the physics.
    folder = pathlib.Path(tempfile.mkdtemp())
    launch = folder / "ur5.launch.yaml"
    launch.write_text("robot: ur5\nnodes:\n  - {name: sim, node: sim, params: {mode: lockstep, tf_rate: 50}}\n"
                      "  - {name: controller_manager, node: controller_manager}\n  - {name: kinematics, node: kinematics}\n")
    with start_teach(port, zport, str(launch)):
        session = zenoh.open(client_config(f"tcp/127.0.0.1:{zport}"))
        pg = browser.new_page()
        try:
            arm = Arm(session, "ur5", UR5)
            pg.goto(f"http://127.0.0.1:{port}/" + OFF)
            live(pg)
            assert pg.locator("#orientation-box").is_visible()
            for axis, v in zip("xyz", position):
                pg.fill(f"#target-{axis}", str(v))
            for axis, v in zip("rpy", rpy):
                pg.fill(f"#rpy-{axis}", str(math.degrees(v)))
            with pg.expect_response(lambda r: "api/solve" in r.url) as response:
                pg.click("#solve")
            solutions = response.value.json()["solutions"]
            assert len(solutions) >= 4 and all(s["fk_error"] < 1e-4 for s in solutions), solutions
            # The joints the pose came from are one of the branches (to the rounding of the pose's
            # digits, and by whole turns: each branch is wrapped to the angles nearest the arm's).
            mine = [i for i, s in enumerate(solutions) if max(abs(math.remainder(a - b, math.tau)) for a, b in zip(s["position"], q)) < 1e-4]
            assert mine, [s["position"] for s in solutions]
            pg.locator("#branches tr.branch").nth(mine[0]).locator("button.branch-move").click()
            arm.reaches(solutions[mine[0]]["position"], tol=5e-3, timeout=90)
        finally:
            pg.close()
            session.close()
            shutil.rmtree(folder, ignore_errors=True)


def test_the_plan_buttons_take_the_arm_around_the_scene_to_the_target_and_back_to_typed_joints(browser):
    """The UR5 at its table (config/ur5_table.scene.yaml) with a crate between the tip and the
    target, added by a script: "plan around the scene" beside the target, then beside the
    typed joints. Each sends a plan/goal that the kinematics node plans and carries out."""
    start = [0.9, -1.2, 1.5, -1.87, -1.57, 0.0]
    target = [-0.45, 0.3, 0.3]
    zport, port = free_port(), page_ports()
    folder = pathlib.Path(tempfile.mkdtemp())
    launch = folder / "ur5_plan.launch.yaml"
    launch.write_text("robot: ur5\nnodes:\n"
                      f"  - {{name: sim, node: sim, params: {{mode: lockstep, tf_rate: 50, initial: {start}}}}}\n"
                      "  - {name: controller_manager, node: controller_manager}\n"
                      f"  - {{name: kinematics, node: kinematics, params: {{scene: {ROOT / 'config' / 'ur5_table.scene.yaml'}}}}}\n")
    with start_teach(port, zport, str(launch)):
        session = zenoh.open(client_config(f"tcp/127.0.0.1:{zport}"))
        pg = browser.new_page()
        try:
            arm = Arm(session, "ur5", UR5)
            plans, tips, came = [], [], threading.Condition()

            def keep(into, kind):
                def on(sample):
                    with came:
                        into.append(braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), kind))
                        came.notify_all()
                return on
            session.declare_subscriber("ur5/plan/result", keep(plans, "PlanResult"))
            session.declare_subscriber("ur5/ee_pose", keep(tips, "PoseStamped"))
            crate = {"name": "crate", "shape": "box", "size": [0.3, 0.1, 0.34],
                     "pose": {"position": {"x": -0.45, "y": 0.0, "z": 0.37}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}}}
            replies = list(session.get("ur5/scene/add", payload=json.dumps(crate), encoding=zenoh.Encoding.APPLICATION_JSON, timeout=60))
            assert replies and replies[0].ok is not None, [r.err.payload.to_string() for r in replies if r.err]
            pg.goto(f"http://127.0.0.1:{port}/" + OFF)
            live(pg)
            arm.at_rest(timeout=90)
            for axis, v in zip("xyz", target):
                pg.fill(f"#target-{axis}", str(v))
            pg.uncheck("#use-rpy")
            pg.click("#plan-to")
            pg.wait_for_function("document.getElementById('result').textContent.startsWith('plan teach-plan')", timeout=180_000)
            with came:
                assert came.wait_for(lambda: plans, 60)
                done = plans[-1]
            assert done["status"] == "succeeded", done
            assert len(done["path"]) >= 2 and done["trajectory"]["points"], done
            assert "succeeded" in pg.locator("#result").text_content()
            with came:
                tip = tips[-1]["pose"]["position"]
            assert math.dist([tip["x"], tip["y"], tip["z"]], target) < 0.01, tip

            # Back to the start, typed in joint space, around the crate again.
            for i, v in enumerate(start):
                pg.fill(f"#value-{i}", str(v))
            n = len(plans)
            pg.click("#plan")
            with came:
                assert came.wait_for(lambda: len(plans) > n, 180), "no plan/result for the typed joints"
                back = plans[-1]
            assert back["status"] == "succeeded", back
            arm.reaches(start, tol=5e-3, timeout=90)
        finally:
            pg.close()
            session.close()
            shutil.rmtree(folder, ignore_errors=True)


def test_a_robot_with_a_gripper_gets_its_controls_and_the_finger_follows(browser):
    launch = ROOT / "examples" / "descriptions" / "gripper_arm" / "launch" / "gripper_arm.launch.yaml"
    zport, port = free_port(), page_ports()
    with start_teach(port, zport, str(launch)):
        session = zenoh.open(client_config(f"tcp/127.0.0.1:{zport}"))
        pg = browser.new_page()
        try:
            finger = Arm(session, "gripper_arm", ["finger_left_joint"])
            pg.goto(f"http://127.0.0.1:{port}/" + OFF)
            live(pg)
            assert pg.locator("#gripper-box").is_visible()
            assert "gripper_controller" in pg.locator("#grippers").text_content()
            pg.click("#gripper-open-0")
            finger.reaches([0.03], tol=2e-3)
            pg.click("#gripper-close-0")
            finger.reaches([0.0], tol=2e-3)
            pg.wait_for_function("document.getElementById('gripper-value-0').textContent.startsWith('0.00')")
        finally:
            pg.close()
            session.close()


def test_joints_of_a_trajectory_controller_follow_the_slider_and_the_typed_values_through_it(browser):
    zport, port = free_port(), page_ports()
    # config/trajectory.launch.yaml in lockstep: a busy machine slows the arm instead of
    # pushing it off its path (the controller aborts 0.1 rad away from it).
    folder = pathlib.Path(tempfile.mkdtemp())
    launch = folder / "trajectory.launch.yaml"
    launch.write_text("robot: arm_model\nnodes:\n  - {name: sim, node: sim, params: {mode: lockstep, tf_rate: 50, initial: [0.0, 0.3, 0.6]}}\n"
                      f"  - {{name: controller_manager, node: controller_manager, params: {{controllers: {ROOT / 'config' / 'arm_model_trajectory.yaml'}}}}}\n")
    with start_teach(port, zport, str(launch)):
        session = zenoh.open(client_config(f"tcp/127.0.0.1:{zport}"))
        pg = browser.new_page()
        try:
            arm = Arm(session)
            pg.goto(f"http://127.0.0.1:{port}/" + OFF)
            live(pg)
            arm.at_rest()
            q = arm.joints()
            value = click_slider_at(pg, "#joint-0", 0.6)
            pg.wait_for_function("document.getElementById('message').textContent.includes('arm_controller/command')")
            arm.reaches([value, q[1], q[2]], tol=5e-3)
            for i, v in enumerate([-0.4, 0.5, -0.3]):
                pg.fill(f"#value-{i}", str(v))
            pg.click("#go")
            arm.reaches([-0.4, 0.5, -0.3], tol=5e-3)
            pg.wait_for_function("document.getElementById('result').textContent.startsWith('arm_controller') && "
                                 "document.getElementById('result').textContent.includes('succeeded')", timeout=60000)
        finally:
            pg.close()
            session.close()
            shutil.rmtree(folder, ignore_errors=True)


def raw_post(port, path, body, headers):
    """A POST as any program (or another site's page) can send it: the status and the answer."""
    import http.client
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        c.request("POST", path, body=body, headers=headers)
        r = c.getresponse()
        return r.status, r.read().decode()
    finally:
        c.close()


# A student's xacro in the LeRobot SO-101's pattern (written here, not copied): a tool frame of
# no mass and no inertia on a fixed joint, no controller file, and a xacro argument for the
# upper arm's length.
SO101_PATTERN_XACRO = """<?xml version="1.0"?>
<robot name="tiny_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="reach" default="0.1"/>
  <xacro:macro name="rod" params="name length radius mass">
    <link name="${name}">
      <visual><origin xyz="0 0 ${length / 2}"/><geometry><cylinder radius="${radius}" length="${length}"/></geometry></visual>
      <inertial><origin xyz="0 0 ${length / 2}"/><mass value="${mass}"/>
        <inertia ixx="${mass * length * length / 12}" ixy="0" ixz="0" iyy="${mass * length * length / 12}" iyz="0" izz="${mass * radius * radius / 2}"/></inertial>
    </link>
  </xacro:macro>
  <xacro:rod name="base" length="0.05" radius="0.04" mass="0.5"/>
  <joint name="waist" type="revolute"><parent link="base"/><child link="upper"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="3"/></joint>
  <xacro:rod name="upper" length="$(arg reach)" radius="0.015" mass="0.1"/>
  <joint name="wrist" type="revolute"><parent link="upper"/><child link="gripper"/><origin xyz="0 0 $(arg reach)"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="3" velocity="3"/></joint>
  <xacro:rod name="gripper" length="0.06" radius="0.01" mass="0.05"/>
  <joint name="gripper_frame_joint" type="fixed"><parent link="gripper"/><child link="gripper_frame_link"/><origin xyz="0 0 0.06"/></joint>
  <link name="gripper_frame_link"><inertial><mass value="1e-9"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>
"""


@pytest.mark.parametrize("case", ["panda", "so101_pattern_xacro"])
def test_any_description_opens_on_the_page_and_its_first_slider_moves_the_arm(browser, tmp_path, case):
    """The built-in Panda; a student's xacro with the SO-101's massless tool frame, no controller
    file and `reach:=0.2`: `braco teach` opens the page, and a click on the first joint's slider
    in Chromium moves that joint to the slider's value."""
    if case == "panda":
        robot, ns, tip_z = ["panda"], "panda", None
    else:
        xacro = tmp_path / "tiny_arm.urdf.xacro"
        xacro.write_text(SO101_PATTERN_XACRO)
        robot, ns, tip_z = [str(xacro), "reach:=0.2"], "tiny_arm", 0.05 + 0.2 + 0.06
    zport, port = free_port(), page_ports()
    with Process([BRACO, "teach", *robot, "--port", port, "--listen", f"tcp/127.0.0.1:{zport}", "--no-multicast", "--token", TOKEN],
                 name=f"braco teach {case}") as teach:
        teach.wait_for("Ctrl-C stops.")
        session = zenoh.open(client_config(f"tcp/127.0.0.1:{zport}"))
        ctx, pg = open_page(browser, f"http://127.0.0.1:{port}/" + OFF)
        try:
            joints = pg.request.get(f"http://127.0.0.1:{port}/api/robot").json()["joints"]
            first = joints[0]["name"]
            arm = Arm(session, ns, [first])
            if tip_z is not None:
                # The argument took: the tool frame stands 0.05 + reach + 0.06 m above the floor.
                pg.wait_for_function(f"document.getElementById('tip').textContent.includes('{tip_z:.3f}')", timeout=60000)
            arm.at_rest()
            value = click_slider_at(pg, "#joint-0", 0.7)
            assert value > 0.2, value
            arm.reaches([value], tol=5e-3)
        finally:
            ctx.close()
            session.close()


def test_without_its_token_from_another_origin_or_host_or_as_text_the_page_moves_nothing(teach):
    """Each request a foreign page, a DNS-rebinding page or another PC could send is refused,
    and nothing reaches the arm: the first command the arm's key hears is the one allowed
    request sent after them all."""
    port, heard, first = teach["port"], [], threading.Event()
    sub = teach["session"].declare_subscriber("arm_model/joint1_position_controller/command",
                                              lambda s: (heard.append(s.payload.to_bytes()), first.set()))
    try:
        body = json.dumps({"name": "base_to_00", "position": 0.5})
        host, good = f"127.0.0.1:{port}", {"Content-Type": "application/json", "Authorization": f"token {TOKEN}"}
        refused = [
            ({"Content-Type": "application/json"}, 401, "no token"),
            ({**good, "Authorization": "token not-the-token"}, 401, "wrong token"),
            ({**good, "Content-Type": "text/plain"}, 415, "application/json"),
            ({**good, "Origin": "http://evil.example"}, 403, "another page"),
            ({**good, "Host": "attacker.example"}, 403, "is not `attacker.example`"),
        ]
        for headers, status, words in refused:
            got, text = raw_post(port, "/api/joint", body, {"Host": host, **headers})
            assert got == status and words in text, (headers, got, text)
        # The cookie the printed URL gives works too, for this origin only.
        allowed = {"Host": host, "Content-Type": "application/json", "Cookie": f"braco_token={TOKEN}", "Origin": f"http://{host}"}
        assert raw_post(port, "/api/joint", json.dumps({"name": "base_to_00", "position": -0.25}), allowed)[0] == 200
        wait_for(first, "the allowed command")
        assert braco_msgs.decode(heard[0], "application/postcard;Float64")["data"] == -0.25, heard
    finally:
        sub.undeclare()


def answer_of(sock, timeout):
    """What the server sends on `sock` until it closes it or `timeout` s pass: (bytes, closed)."""
    sock.settimeout(timeout)
    got = b""
    try:
        while True:
            chunk = sock.recv(65536)
            if not chunk:
                return got, True
            got += chunk
            if b"\r\n\r\n" in got and b"Content-Length" in got:
                head, _, rest = got.partition(b"\r\n\r\n")
                length = int(next(l.split(b":")[1] for l in head.split(b"\r\n") if l.lower().startswith(b"content-length")))
                if len(rest) >= length:
                    return got, False
    except socket.timeout:
        return got, False


def test_slow_huge_or_broken_requests_are_answered_or_dropped_in_bounded_time_and_others_are_served(teach):
    """Half-sent requests (slow-loris), a header line of 5 MB, a body that never ends, a body
    over 64 KiB and a body that is not JSON: each gets its answer or its connection closed
    within the server's bounds (5 s for headers, 5 s for a body), while a normal request on
    another connection is answered at once; nothing reaches the arm."""
    port = teach["port"]
    host = f"127.0.0.1:{port}"
    heard = []
    sub = teach["session"].declare_subscriber("arm_model/joint1_position_controller/command", lambda s: heard.append(s))
    auth = f"Host: {host}\r\nAuthorization: token {TOKEN}\r\nContent-Type: application/json\r\n"
    socks = []
    try:
        # 64 connections that send half a request line and wait (a server with a thread per
        # connection and no header timeout stops answering anyone).
        for _ in range(64):
            s = socket.create_connection(("127.0.0.1", port), timeout=10)
            s.sendall(b"GET /api/state HTTP/1.1\r\nHost: 127.0.0.1")
            socks.append(s)
        # Meanwhile, another client is served.
        import http.client
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        c.request("GET", "/api/robot", headers={"Authorization": f"token {TOKEN}"})
        assert c.getresponse().status == 200
        c.close()
        # Each half request is closed by the server within its header bound (5 s), give or take.
        t0 = time.monotonic()
        for s in socks:
            _, closed = answer_of(s, timeout=30)
            assert closed, "a half-sent request was still open after 30 s"
        assert time.monotonic() - t0 < 30
        # A header line of 5 MB: refused (431) or closed, without reading it all.
        big = socket.create_connection(("127.0.0.1", port), timeout=10)
        socks.append(big)
        try:
            big.sendall(f"GET /api/state HTTP/1.1\r\nHost: {host}\r\nX-Big: ".encode() + b"a" * (5 * 1024 * 1024) + b"\r\n\r\n")
        except OSError:
            pass  # the server closed the connection while the header came: what is wanted
        got, closed = answer_of(big, timeout=30)
        assert closed or b" 431 " in got.split(b"\r\n")[0], got[:200]
        # A body announced and never finished: 408 within the body bound.
        slow = socket.create_connection(("127.0.0.1", port), timeout=10)
        socks.append(slow)
        slow.sendall(f"POST /api/joint HTTP/1.1\r\n{auth}Content-Length: 100\r\n\r\n{{\"name\"".encode())
        got, _ = answer_of(slow, timeout=30)
        assert b" 408 " in got.split(b"\r\n")[0] and b"did not come within 5 s" in got, got[:300]
        # A body over 64 KiB: 413; a body that is not JSON: 400.
        body = json.dumps({"name": "base_to_00", "position": 0.5, "pad": "x" * (70 * 1024)})
        status, text = raw_post(port, "/api/joint", body, {"Host": host, "Content-Type": "application/json", "Authorization": f"token {TOKEN}"})
        assert status == 413 and "over 64 KiB" in text, (status, text[:200])
        status, text = raw_post(port, "/api/joint", "{not json", {"Host": host, "Content-Type": "application/json", "Authorization": f"token {TOKEN}"})
        assert status == 400 and "not JSON" in text, (status, text)
        assert not heard, f"the arm heard {len(heard)} command(s)"
    finally:
        for s in socks:
            s.close()
        sub.undeclare()


def test_the_3d_views_recording_is_readable_from_the_pages_origin_only(teach):
    """rerun's gRPC server (on loopback: the page's viewer reads it through the page), answers a
    browser's preflight with the page's origin allowed and another site's not, on any port,
    the page's own included (no Access-Control-Allow-Origin: the browser then refuses that
    site the recording). rerun's own list lets any port of 127.0.0.1 and localhost read it."""
    import http.client
    grpc = teach["port"] + 1

    def preflight(origin):
        c = http.client.HTTPConnection("127.0.0.1", grpc, timeout=30)
        try:
            c.request("OPTIONS", "/rerun.sdk_comms.v1alpha1.MessageProxyService/ReadMessages",
                      headers={"Origin": origin, "Access-Control-Request-Method": "POST",
                               "Access-Control-Request-Headers": "content-type,x-grpc-web"})
            r = c.getresponse()
            r.read()
            return r.getheader("Access-Control-Allow-Origin")
        finally:
            c.close()

    own = f"http://127.0.0.1:{teach['port']}"
    assert preflight(own) == own
    for other in ("http://evil.example", f"http://evil.example:{teach['port']}", f"http://10.0.0.7:{teach['port']}", "null"):
        assert preflight(other) is None, other


def wait_for(event, what, timeout=60):
    assert event.wait(timeout), f"{what} did not come within {timeout} s"


def test_the_page_is_only_for_whoever_has_its_url(browser):
    """Without --token, braco prints the page's URL with a new random token; the page opened
    by it works, the same page without it gets nothing."""
    zport, port = free_port(), page_ports()
    with start_teach(port, zport, token=None) as proc:
        line = proc.wait_for("teach: the page is at")
        url = line.split("the page is at ", 1)[1].split()[0]
        assert "?token=" in url and len(url.split("?token=")[1]) == 32, line
        ctx = browser.new_context()
        try:
            pg = ctx.new_page()
            pg.goto(f"http://127.0.0.1:{port}/?viewer=off")
            assert pg.request.get(f"http://127.0.0.1:{port}/api/robot").status == 401
            pg.goto(url + "&viewer=off")
            live(pg)
            assert pg.request.get(f"http://127.0.0.1:{port}/api/robot").status == 200
        finally:
            ctx.close()


def test_at_a_terminal_on_a_desktop_the_printed_url_opens_in_the_browser_and_under_a_script_it_does_not(tmp_path):
    """As Jupyter does: braco at a terminal (here a pseudo-terminal, `script`) with a desktop
    (`DISPLAY`) hands the page's URL, token and all, to `xdg-open` (here one that writes it
    down); under a script (output to a pipe), or with --no-browser, it does not."""
    opened = tmp_path / "opened.txt"
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "xdg-open").write_text(f'#!/bin/sh\necho "$1" > {opened}.part && mv {opened}.part {opened}\n')
    (bin_dir / "xdg-open").chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "DISPLAY": ":99"}

    def teach(*extra):
        zport, port = free_port(), page_ports()
        return port, [BRACO, "teach", "--port", port, "--listen", f"tcp/127.0.0.1:{zport}", "--no-multicast", "--token", TOKEN,
                      *extra]

    port, cmd = teach()
    with Process(cmd, env=env, name="teach under a script") as piped:
        piped.wait_for("Ctrl-C stops.")
        assert "desktop's browser" not in piped.output, piped.output
    port, cmd = teach("--no-browser")
    with Process(["script", "-qfec", " ".join(map(str, cmd)), "/dev/null"], env=env, name="teach --no-browser at a terminal") as p:
        p.wait_for("Ctrl-C stops.")
        assert "desktop's browser" not in p.output, p.output
    assert not opened.exists()
    port, cmd = teach()
    with Process(["script", "-qfec", " ".join(map(str, cmd)), "/dev/null"], env=env, name="teach at a terminal") as p:
        p.wait_for("opening it in the desktop's browser")
        deadline = time.monotonic() + 60
        while not opened.exists():
            assert time.monotonic() < deadline, "xdg-open was not called within 60 s"
            time.sleep(0.1)  # polls for the file xdg-open writes
        assert opened.read_text().strip() == f"http://127.0.0.1:{port}/?token={TOKEN}"
