"""A full classroom on one router: 30 students' traffic through one `braco router` with the
classroom's access control, the teacher's logger recording the whole lab.

Two cores cannot carry 30 simulators, so 29 students are replayed traffic at the real rates
(joint_states at 50 Hz, tf at 50 Hz, from one process holding 29 Zenoh sessions, each with
its student's credentials) and one student runs the real `braco launch`, whose goal → result
latency is measured. Numbers are printed (run with `-s`) and kept in docs/benchmarks.md.
"""

import json
import os
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import threading
import time

import pytest
import zenoh

from _common import BRACO, Process, free_port, wait_for_subscriber  # noqa: E402
import braco_msgs  # noqa: E402

STUDENTS = 30
RATE = 50.0  # Hz, joint_state_controller's publish_rate in the paper's YAML
SECONDS = float(os.environ.get("BRACO_LOAD_SECONDS", "8"))
NAMES = ["base_to_00", "00_to_01", "01_to_02"]


def proc_usage(pid):
    """(CPU seconds, resident MB) of a process, from /proc."""
    stat = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    cpu = (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK")
    rss = next(int(l.split()[1]) for l in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines() if l.startswith("VmRSS"))
    return cpu, rss / 1024


class Replayed:
    """Students 1…N-1: joint_states and tf at 50 Hz each, as a running arm sends them."""

    def __init__(self, configs, students):
        self.sessions, self.pubs = [], []
        for s in students:
            conf = zenoh.Config.from_file(str(configs / f"{s}.json5"))
            session = zenoh.open(conf)
            ns = f"lab/{s}/arm_model"
            self.sessions.append(session)
            self.pubs.append((session.declare_publisher(f"{ns}/joint_states"), session.declare_publisher(f"{ns}/tf")))
        self.sent, self.error = 0, None
        self._stop = threading.Event()

    def run(self, seconds):
        try:
            self._run(seconds)
        except Exception as e:  # noqa: BLE001 - reported by the test
            self.error = e

    def _run(self, seconds):
        period, t0, k = 1.0 / RATE, time.monotonic(), 0
        while not self._stop.is_set() and k < seconds * RATE:
            stamp = k * period
            q = [0.1 * k % 3.0, 0.3, 0.6]
            js, enc = braco_msgs.encode("JointState", {"stamp": stamp, "name": NAMES, "position": q, "velocity": [0.0] * 3, "effort": [0.0] * 3})
            tf, tf_enc = braco_msgs.encode("LinkPoses", {"stamp": stamp, "name": [], "pose": []})
            for j, t in self.pubs:
                j.put(js, encoding=enc)
                t.put(tf, encoding=tf_enc)
            self.sent += 1
            k += 1
            delay = t0 + k * period - time.monotonic()
            if delay > 0:
                self._stop.wait(delay)  # the 50 Hz clock of a joint_state_controller, not a synchronisation

    def close(self):
        self._stop.set()
        for s in self.sessions:
            s.close()


def stuck(session, counts, counted, sent, seen):
    """What went on in s00's launch when a goal's result does not come: whether its
    simulator still published joint states (the teacher's copy) since the goal was sent, and
    whether its kinematics node still answers a service."""
    with counted:
        stamps = list(counts["lab/s00/arm_model"])
    last = f", the last stamped {stamps[-1]:.3f} s" if stamps else ""
    sim = f"the teacher got {len(stamps) - seen} joint_states of s00 since the goal was sent{last}"
    request = {"position": [0.0, 0.3, 0.6]}
    try:
        replies = list(session.get("lab/s00/arm_model/fk/compute", payload=json.dumps(request),
                                   encoding=zenoh.Encoding.APPLICATION_JSON, timeout=10))
        answer = f"fk/compute answered {len(replies)} time(s)" if replies else "fk/compute did not answer within 10 s"
    except Exception as e:  # noqa: BLE001 - a diagnosis, reported as it is
        answer = f"fk/compute failed: {e!r}"
    return f"{sim}; {answer} (asked {time.monotonic() - sent:.0f} s after the goal)"


@pytest.fixture(scope="module")
def classroom():
    configs = pathlib.Path(tempfile.mkdtemp())
    students = [f"s{i:02d}" for i in range(STUDENTS)]
    (configs / "roster.txt").write_text("\n".join(students) + "\n")
    port = free_port()
    r = subprocess.run([BRACO, "classroom", "init", "--roster", configs / "roster.txt", "--out", configs,
                        "--listen", f"tls/127.0.0.1:{port}", "--router-host", "127.0.0.1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    try:
        with Process([BRACO, "router", "--config", configs / "router.json5"], name="braco router") as router:
            router.wait_for("listening on")
            yield configs, students, router
    finally:
        shutil.rmtree(configs, ignore_errors=True)


def test_thirty_students_through_one_router_lose_no_joint_state_and_the_teacher_keeps_up(classroom):
    configs, students, router = classroom
    namespaces = [f"lab/{s}/arm_model" for s in students]
    rrd = configs / "class.rrd"
    with Process([BRACO, "launch", "--config", configs / "s00.json5", "--prefix", "lab/s00"], name="s00's launch") as real, \
         Process([BRACO, "run", "logger", "--config", configs / "teacher.json5", "--namespace", "lab/teacher",
                  "--params", json.dumps({"namespaces": namespaces}), "--save", rrd], name="the teacher's logger") as logger:
        real.wait_for("Ctrl-C stops.")
        logger.wait_for("logger: recording to")
        counts, counted = {ns: [] for ns in namespaces}, threading.Condition()

        def on_states(sample):
            ns = str(sample.key_expr).rsplit("/joint_states", 1)[0]
            stamp = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))["stamp"]
            with counted:
                counts[ns].append(stamp)
                counted.notify_all()

        teacher = zenoh.open(zenoh.Config.from_file(str(configs / "teacher.json5")))
        teacher.declare_subscriber("lab/*/arm_model/joint_states", on_states)
        s00 = zenoh.open(zenoh.Config.from_file(str(configs / "s00.json5")))
        replayed = Replayed(configs, students[1:])
        try:
            wait_for_subscriber(replayed.pubs[-1][0], "the teacher's subscription")
            logger.wait_for("logger: lab/s00/arm_model is here")
            cpu0, _ = proc_usage(router.proc.pid)
            feeder = threading.Thread(target=replayed.run, args=(SECONDS,))
            t0 = time.monotonic()
            feeder.start()
            # The real student's goals meanwhile: small moves, goal → result through the router.
            latencies = []
            results, came = {}, threading.Condition()

            def on_result(sample):
                r = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding))
                with came:
                    results[r["id"]] = (time.monotonic(), r)
                    came.notify_all()

            s00.declare_subscriber("lab/s00/arm_model/fk/result", on_result)
            pub = s00.declare_publisher("lab/s00/arm_model/fk/goal", encoding=zenoh.Encoding.APPLICATION_JSON)
            wait_for_subscriber(pub, "s00's kinematics node")
            k = 0
            while feeder.is_alive():
                k += 1
                gid = f"load-{k}"
                sent = time.monotonic()
                with counted:
                    seen = len(counts["lab/s00/arm_model"])
                pub.put(json.dumps({"id": gid, "position": [0.0, 0.3 + 0.01 * (k % 2), 0.6]}))
                with came:
                    # A result always comes (succeeded, or timed_out after 10 s of simulated
                    # time), but simulated time runs slower than the wall clock while the
                    # machine cannot keep up (the simulator waits for its controllers): a
                    # generous guard, and what the launch said if even that runs out.
                    got = came.wait_for(lambda: gid in results, timeout=120)
                assert got, f"no result for goal {gid} within 120 s; {stuck(s00, counts, counted, sent, seen)}; the launch said:\n{real.output[-6000:]}"
                latencies.append(results[gid][0] - sent)
            feeder.join()
            assert replayed.error is None, f"the replay failed: {replayed.error!r}"
            # The last messages' way through the router: wait for the teacher to have them all
            # before the replaying sessions close (a session that closes drops what it has not
            # sent yet; what is still missing after that is counted as lost below).
            with counted:
                counted.wait_for(lambda: all(len(set(counts[ns])) >= replayed.sent for ns in namespaces[1:]), timeout=30)
            elapsed = time.monotonic() - t0
            cpu1, rss = proc_usage(router.proc.pid)
        finally:
            # Every session closed whatever happened: an open one's callback threads would
            # keep the test's Python from exiting.
            replayed.close()
            s00.close()
            teacher.close()
        logger.stop()
    lost = {ns: replayed.sent - len(set(counts[ns])) for ns in namespaces[1:]}
    ok = [r for _, r in results.values() if r["status"] == "succeeded"]
    p50, p99 = statistics.median(latencies), sorted(latencies)[max(0, int(len(latencies) * 0.99) - 1)]
    down = [l for l in logger.lines if "the recording is downsampled" in l]
    slow = [l for l in real.lines if "behind the wall clock" in l]
    print(f"\n{STUDENTS} students ({STUDENTS - 1} replayed at {RATE:.0f} Hz joint_states + tf, 1 real) for {elapsed:.1f} s: "
          f"{(STUDENTS - 1) * replayed.sent * 2 / elapsed:.0f} msg/s into the router; router CPU {100 * (cpu1 - cpu0) / elapsed:.0f} % "
          f"of a core, {rss:.0f} MB resident; teacher lost {sum(lost.values())} of {(STUDENTS - 1) * replayed.sent} joint_states; "
          f"goal → result p50 {1000 * p50:.0f} ms, p99 {1000 * p99:.0f} ms over {len(latencies)} goals; "
          f"logger downsampled: {'yes, ' + down[0].strip() if down else 'no'}; "
          f"s00's simulator behind the wall clock: {slow[-1].strip() if slow else 'never'}")
    missing = {ns: sorted({k * (1.0 / RATE) for k in range(replayed.sent)} - set(counts[ns])) for ns, n in lost.items() if n}
    assert not any(lost.values()), f"the teacher missed joint_states (stamps missing, in s): {missing}"
    assert len(ok) == len(latencies), [r for _, r in results.values() if r["status"] != "succeeded"][:3]
    assert replayed.sent >= 0.9 * SECONDS * RATE, f"the replay could only send {replayed.sent} rounds in {SECONDS} s"
