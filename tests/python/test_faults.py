"""Faults during motion: each node of `braco launch --restart on-failure`, and the router, killed
with SIGKILL while the arm moves. Each comes back, the arm is held (never flung) while its
controller is away, and the next goal succeeds."""

import json
import os
import re
import select
import signal
import subprocess
import threading
import time

import pytest
import zenoh

from _common import BRACO, Process, client_config, free_port, run_example  # noqa: E402
from conftest import launched  # noqa: E402
import braco_msgs  # noqa: E402

NS = "arm_model"


class Joints:
    """Every `hardware/state` message of the simulator (1 kHz), by its stamp (simulated s):
    what the arm does even while the controller manager, which publishes joint_states, is away."""

    def __init__(self, session):
        self.session = session
        self.samples, self._lock = [], threading.Lock()
        self._new = threading.Condition(self._lock)
        self._sub = session.declare_subscriber(f"{NS}/hardware/state", self._on)

    def _on(self, sample):
        msg = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
        with self._new:
            self.samples.append((msg["stamp"], msg["position"], msg["velocity"]))
            self._new.notify_all()

    def wait(self, what, predicate, timeout=60.0):
        """The first sample from now on that satisfies `predicate(stamp, position, velocity)`."""
        deadline = time.monotonic() + timeout
        with self._new:
            start = len(self.samples)
            while True:
                for t, q, v in self.samples[start:]:
                    if predicate(t, q, v):
                        return t, q, v
                start = len(self.samples)
                left = deadline - time.monotonic()
                assert left > 0, f"no joint_states message showed {what} within {timeout:.0f} s"
                self._new.wait(min(left, 0.5))

    def settled(self, what, still=0.3, timeout=60.0):
        """Waits until the arm has been at rest (every joint slower than 2 mrad/s) for `still`
        simulated seconds: after a start, when the processes' start-up has stopped jolting the
        1 kHz loop between the simulator and the controllers."""
        since = [None]

        def rest(t, q, v):
            if max(abs(x) for x in v) > 2e-3:
                since[0] = None
                return False
            since[0] = t if since[0] is None else since[0]
            return t - since[0] >= still

        self.wait(what, rest, timeout)

    def since(self, t0, until=float("inf")):
        with self._lock:
            return [(t, q, v) for t, q, v in self.samples if t0 <= t <= until]


def goal(flags, joints):
    """An FK goal sent by examples/python/move_joints.py, as a student would; its result."""
    r, results = run_example("move_joints.py", *joints, *flags, "--timeout", "30")
    assert results, f"move_joints.py gave no result:\n{r.stdout}{r.stderr}"
    return results[0]


START, GOAL = [0.0, 0.3, 0.3], [0.8, -0.4, 0.9]
# The step from START to GOAL without a fault peaks at 2.3 rad/s and does not overshoot
# (measured with this launch); a fault may cost a little more, never a fling.
PEAK = 3.0
OVERSHOOT = 0.15


def assert_not_flung(samples):
    for t, q, v in samples:
        assert max(abs(x) for x in v) < PEAK, f"at {t:.3f} s the arm moved at {v} rad/s (a fling)"
        for i, (x, a, b) in enumerate(zip(q, START, GOAL)):
            assert min(a, b) - OVERSHOOT < x < max(a, b) + OVERSHOOT, f"at {t:.3f} s joint {i} is at {x:.3f} rad, off its path"


def pid_of(launch, node, start=0):
    line = launch.wait_for(f"started node /{NS}/{node} ({node}) as process", start=start)
    return int(re.search(r"as process (\d+)", line).group(1))


def publish_goal(session, position):
    """An FK goal whose result nobody waits for: the arm is moving when the fault comes."""
    session.put(f"{NS}/fk/goal", json.dumps({"id": f"fault-{time.time():.3f}", "position": position}),
                encoding=zenoh.Encoding.APPLICATION_JSON)


@pytest.fixture(scope="module")
def supervised():
    with launched("--restart", "on-failure", ready=None) as (endpoint, launch):
        for node in ("sim", "controller_manager", "kinematics"):
            launch.wait_for(f"started node /{NS}/{node} ({node})\n")
        with zenoh.open(client_config(endpoint)) as session:
            joints = Joints(session)
            joints.wait("the arm", lambda t, q, v: True)
            joints.settled("the arm at rest after the start")
            yield launch, joints, ["--connect", endpoint, "--no-multicast"]


@pytest.mark.parametrize("node", ["controller_manager", "sim", "kinematics"])
def test_a_node_killed_during_motion_is_restarted_and_the_arm_is_held_meanwhile(supervised, node):
    launch, joints, flags = supervised
    assert goal(flags, START)["status"] == "succeeded"
    mark = len(launch.lines)
    pid = pid_of(launch, node)
    publish_goal(joints.session, GOAL)
    t_kill, _, _ = joints.wait("the arm moving", lambda t, q, v: max(abs(x) for x in v) > 0.2)
    subprocess.run(["kill", "-9", str(pid)], check=True)
    launch.wait_for(f"node /{NS}/{node} ({node}) (process {pid}) was killed by signal 9 (SIGKILL)", start=mark)
    back = len(launch.lines)
    launch.wait_for(f"started node /{NS}/{node} ({node})\n", start=back)
    if node == "controller_manager":
        # No controller: within command_timeout (0.05 s) the simulator brakes. The new
        # controller manager cannot command before the 0.5 s restart pause is over: between
        # 0.3 and 0.5 s after the kill, the arm must be still.
        launch.wait_for("no command for", start=mark)
        assert_not_flung(joints.since(t_kill))
        held = joints.since(t_kill + 0.3, t_kill + 0.5)
        assert held, "no hardware/state from the simulator while the controllers were away"
        assert all(max(abs(x) for x in v) < 0.02 for _, _, v in held), f"not held: {held[-1]}"
    if node == "kinematics":
        # The goal goes on without the node that sent it: the controllers have its set-points.
        assert_not_flung(joints.since(t_kill))
    # (A new simulator starts from the initial pose; the controllers hold it there.)
    joints.settled(f"the arm at rest after the new {node} started")
    result = goal(flags, [0.2, 0.4, 0.1])
    if result["status"] != "succeeded":
        print(launch.output[-6000:])  # in the report: what the nodes said meanwhile
    assert result["status"] == "succeeded", {k: result[k] for k in ("status", "message", "commanded", "measured", "time_to_settle")}


class Throttled:
    """A process stopped for `stop` of every `stop + run` seconds (SIGSTOP, SIGCONT), as a
    busy machine leaves a process waiting for a core; running again when it ends."""

    def __init__(self, pid, stop=0.020, run=0.005):
        self.pid, self.stop, self.run = pid, stop, run
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self):
        try:
            while not self._done.is_set():
                os.kill(self.pid, signal.SIGSTOP)
                time.sleep(self.stop)
                os.kill(self.pid, signal.SIGCONT)
                time.sleep(self.run)
        finally:
            os.kill(self.pid, signal.SIGCONT)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._done.set()
        self._thread.join()


def test_a_controller_manager_that_answers_late_still_brings_the_arm_to_its_goal(supervised):
    """The controller manager's process stopped for 20 ms of every 25: the simulator waits for
    its answers instead of running on by the wall clock (before, every goal timed out this way,
    the arm oscillating around it, as on a loaded CI machine); simulated time runs slower than
    the wall clock, and the simulator says so on rosout."""
    launch, joints, flags = supervised
    assert goal(flags, START)["status"] == "succeeded"
    pids = re.findall(rf"started node /{NS}/controller_manager \(controller_manager\) as process (\d+)", launch.output)
    mark = len(launch.lines)
    with Throttled(int(pids[-1])):
        t0 = joints.wait("a state", lambda t, q, v: True)[0]
        result = goal(flags, GOAL)
        # Still throttled: the simulator reports at most every 10 s (wall clock), so on a busy
        # machine that made it report just before `mark`, the next report comes after the goal.
        launch.wait_for("behind the wall clock", start=mark)
    assert result["status"] == "succeeded", {k: result[k] for k in ("status", "message", "commanded", "measured", "time_to_settle")}
    assert result["position_error"] < 1e-3, result
    assert_not_flung(joints.since(t0))


def still_running(pids, timeout=0.0):
    """The names of `pids` ({name: pid}) whose process has not ended within `timeout` s:
    each process's pidfd turns readable when it ends."""
    fds = {}
    for name, pid in pids.items():
        try:
            fds[name] = os.pidfd_open(pid)
        except ProcessLookupError:
            pass
    try:
        deadline = time.monotonic() + timeout
        while fds:
            ended, _, _ = select.select(list(fds.values()), [], [], max(0.0, deadline - time.monotonic()))
            if not ended:
                break
            for name in [n for n, fd in fds.items() if fd in ended]:
                os.close(fds.pop(name))
        return sorted(fds)
    finally:
        for fd in fds.values():
            os.close(fd)


def test_a_node_that_exits_cleanly_is_not_restarted_and_ctrl_c_ends_every_process():
    with launched("--restart", "on-failure", ready=None) as (_, launch):
        pids = {n: pid_of(launch, n) for n in ("sim", "controller_manager", "kinematics")}
        launch.wait_for(f"started node /{NS}/kinematics (kinematics)\n")
        subprocess.run(["kill", "-INT", str(pids["kinematics"])], check=True)
        launch.wait_for(f"node /{NS}/kinematics (kinematics) (process {pids['kinematics']}) exited normally; not restarted")
        assert launch.stop() == 0
    alive = still_running(pids)
    assert not alive, f"still running after the launch stopped: {alive}"


def test_the_launch_killed_with_sigkill_takes_its_nodes_with_it():
    with launched("--restart", "on-failure", ready=None) as (_, launch):
        pids = {n: pid_of(launch, n) for n in ("sim", "controller_manager", "kinematics")}
        launch.proc.kill()
        launch.proc.wait()
        alive = still_running(pids, timeout=30)
        assert not alive, f"orphaned: {alive}"


def what_drives_the_arm(session, controllers=3, timeout=5.0):
    """The last joint state (with the efforts the simulator applied) and the last state of
    each of the arm's `controllers` position controllers, once all have been heard (at most
    `timeout` s): for the report of a failed test."""
    last, cond = {}, threading.Condition()

    def keep(sample):
        with cond:
            last[str(sample.key_expr)] = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
            cond.notify_all()

    subs = [session.declare_subscriber(k, keep) for k in ("arm_model/joint_states", "arm_model/$*_position_controller/state")]
    with cond:
        cond.wait_for(lambda: "arm_model/joint_states" in last and len(last) > controllers, timeout)
    for sub in subs:
        sub.undeclare()
    return "\n".join(f"{k}: {m}" for k, m in sorted(last.items()))


def test_the_router_killed_during_motion_comes_back_and_the_arm_is_where_it_was():
    port = free_port()
    router_at = f"tcp/127.0.0.1:{port}"
    with Process([BRACO, "router", "--listen", router_at], name="braco router") as router:
        router.wait_for("listening on")
        # The classroom's layout: the nodes of one arm in one process (their 1 kHz loop stays
        # in it), the process a client of the router.
        with Process([BRACO, "launch", "--mode", "client", "--connect", router_at], name="braco launch") as launch:
            launch.wait_for("Ctrl-C stops.")
            flags = ["--connect", router_at, "--no-multicast"]
            with zenoh.open(client_config(router_at)) as session:
                joints = Joints(session)
                joints.wait("the arm", lambda t, q, v: True)
                joints.settled("the arm at rest after the start")
                assert goal(flags, START)["status"] == "succeeded"
                publish_goal(session, GOAL)
                t_kill, _, _ = joints.wait("the arm moving", lambda t, q, v: max(abs(x) for x in v) > 0.2)
                router.proc.kill()
                router.proc.wait()
                with Process([BRACO, "router", "--listen", router_at], name="braco router (again)") as again:
                    again.wait_for("listening on")
                    # The launch reconnects by itself; meanwhile its nodes went on with the goal.
                    joints.wait("the arm again, through the new router", lambda t, q, v: True, timeout=90)
                    settled = joints.wait("the arm at rest", lambda t, q, v: max(abs(x) for x in v) < 1e-3)[0]
                    assert_not_flung(joints.since(t_kill, settled))
                    result = goal(flags, [0.2, 0.4, 0.1])
                    if result["status"] != "succeeded":
                        print(launch.output[-6000:])  # in the report: what the nodes said meanwhile
                        # And what holds the arm: each controller's set point and effort, and
                        # the effort the simulator applied (0 while its brake's servo holds a joint).
                        print(what_drives_the_arm(session))
                    assert result["status"] == "succeeded", {k: result[k] for k in ("status", "message", "commanded", "measured", "time_to_settle")}
