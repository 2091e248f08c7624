"""The contract between your node and braco. You do not need to edit this file.

Your function is in fk_node.py (`forward_kinematics`), ik_node.py (`inverse_kinematics`) or
jacobian_node.py (`jacobian`, `manipulability`, `joint_velocities`); this file does the rest,
as braco's own kinematics node does:

    P/fk/goal  JointGoal (joint angles, rad)  -> forward_kinematics(q)  -> the tip's pose
    P/ik/goal  PoseGoal  (a tip position, m)  -> inverse_kinematics(p)  -> every solution
    P/jacobian/compute (a query: JointGoal)   -> jacobian(q), manipulability(J) -> a Jacobian
    P/velocity/goal VelocityGoal (m/s, for s) -> joint_velocities(J, v) at each joint state,
                                                 integrated into the position commands in
                                                 steps of at most 1/50 s
    P/trajectory/compute (a query: TrajectoryGoal) -> cubic, quintic or trapezoidal -> samples
    P/planner/plan (a query: PlanGoal)        -> plan(start, goal, is_free, motion_is_free, rng)
                                                 -> a path (its checks: P/collision/check)

then sends the angles to the position controllers (P/<controller>/command), waits until the
arm has settled (P/joint_states), and answers on P/fk/result or P/ik/result with a
MotionResult that carries the joints measured. A goal it cannot carry out (wrong number of
joints, outside the limits, your function said no or raised) gets a `rejected` result with
the reason, and nothing moves.

P, the robot's namespace: --namespace, else $BRACO_NAMESPACE, else the one in robot.json.
The network: --connect ENDPOINT, --mode, --no-multicast, --config FILE (a Zenoh JSON5 file,
such as a classroom's), else $BRACO_CONNECT, $BRACO_MODE, $BRACO_NO_MULTICAST and
$BRACO_ZENOH_CONFIG: the variables `braco grade` sets when it starts your node.

Needs only `pip install eclipse-zenoh==1.10.2`; braco_msgs.py (next to this file) decodes
what braco's nodes send.
"""

import argparse
import json
import math
import os
import pathlib
import queue
import random
import sys
import threading
import time
import traceback

import zenoh

import braco_msgs

HERE = pathlib.Path(__file__).resolve().parent
ROBOT = json.loads((HERE / "robot.json").read_text())
JOINTS = [j["name"] for j in ROBOT["joints"]]
LOWER = [j["lower"] for j in ROBOT["joints"]]
UPPER = [j["upper"] for j in ROBOT["joints"]]
CONTROLLERS = [j["controller"] for j in ROBOT["joints"]]
# rad/s: the URDF's velocity limits (None: none given).
VELOCITY = [j.get("velocity") for j in ROBOT["joints"]]

# rad: every joint within this of its command counts as there ...
TOLERANCE = 1e-3
# rad/s: ... and slower than this.
SETTLE_VELOCITY = 5e-3
# s of simulated time a goal may take to settle after the move itself (the slowest joint's
# travel at its velocity limit), before it times out; braco's own node waits as long.
TIMEOUT = 10.0
# s of wall-clock time without joint_states before a goal gives up (no simulator?).
SILENCE = 10.0
# s: the longest step of a velocity goal integrated with one Jacobian, the period of
# joint_state_controller's publish_rate (50 Hz); a longer gap between states is cut into these.
STEP = 1 / 50
# The manipulability below which joint_velocities stops the arm: braco's floor for this robot,
# 10 % of the largest of its sample poses (robot.json; the grader uses the same).
MIN_MANIPULABILITY = ROBOT.get("min_manipulability", 0.0)
JSON = zenoh.Encoding.APPLICATION_JSON


class Refused(Exception):
    """Raise it from your function to refuse a goal; its text is the result's message."""


def serve_fk(forward_kinematics):
    """Runs an FK node: goals on P/fk/goal, `forward_kinematics(q)` for each."""
    _Node("fk", "JointGoal", lambda goal, current: _plan_fk(forward_kinematics, goal), forward_kinematics).run()


def serve_ik(inverse_kinematics):
    """Runs an IK node: goals on P/ik/goal, `inverse_kinematics(position)` for each."""
    _Node("ik", "PoseGoal", lambda goal, current: _plan_ik(inverse_kinematics, goal, current), None).run()


def serve_jacobian(jacobian, manipulability, joint_velocities):
    """Runs a Jacobian node: `jacobian(q)` and `manipulability(J)` answer P/jacobian/compute;
    P/velocity/goal moves the tip by `joint_velocities(J, v)` at every joint state."""
    _JacobianNode(jacobian, manipulability, joint_velocities).run()


def serve_planner(plan):
    """Runs a planner: P/planner/plan answered by `plan`, its collision checks asked of braco's
    kinematics node (P/collision/check)."""
    _PlannerNode(plan).run()


def serve_trajectory(cubic, quintic, trapezoidal):
    """Runs a trajectory node: P/trajectory/compute answered by the function of the profile asked."""
    _TrajectoryNode({"cubic": cubic, "quintic": quintic, "trapezoidal": trapezoidal}).run()


def matrix_from(j, rows=6, cols=None):
    """A list of `rows` lists of `cols` floats from a nested list or a numpy array."""
    cols = len(JOINTS) if cols is None else cols
    try:
        m = [[float(j[r][c]) for c in range(cols)] for r in range(rows)]
        if len(j) != rows or any(len(row) != cols for row in j):
            raise IndexError
    except (TypeError, IndexError, ValueError):
        raise Refused(f"jacobian returned {j!r}: expected {rows} rows of {cols} numbers") from None
    if not all(math.isfinite(v) for row in m for v in row):
        raise Refused(f"jacobian returned a matrix with NaN or infinity: {m}")
    return m


def pose_from_matrix(t):
    """A geometry_msgs/Pose dict from a 4x4 homogeneous transform (nested lists or numpy)."""
    try:
        m = [[float(t[i][j]) for j in range(4)] for i in range(4)]
    except (TypeError, IndexError, ValueError) as e:
        raise Refused(f"forward_kinematics returned {t!r}: expected a 4x4 matrix ({e})") from None
    if not all(math.isfinite(v) for row in m for v in row):
        raise Refused(f"forward_kinematics returned a matrix with NaN or infinity: {m}")
    (r00, r01, r02, x), (r10, r11, r12, y), (r20, r21, r22, z), _ = m
    # The quaternion of a rotation matrix, from its largest component (Shepperd's method).
    trace = r00 + r11 + r22
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s)
    elif r00 > r11 and r00 > r22:
        s = 2.0 * math.sqrt(max(1.0 + r00 - r11 - r22, 1e-300))
        q = (0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s)
    elif r11 > r22:
        s = 2.0 * math.sqrt(max(1.0 + r11 - r00 - r22, 1e-300))
        q = ((r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 + r22 - r00 - r11, 1e-300))
        q = ((r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s)
    n = math.sqrt(sum(c * c for c in q)) or 1.0
    qx, qy, qz, qw = (c / n for c in q)
    return {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}


ZERO_POSE = {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}


def _call(function, *args):
    """Your function's answer; NotImplementedError and any other error become a refusal."""
    name = function.__name__
    try:
        return function(*args)
    except Refused:
        raise
    except NotImplementedError:
        file = pathlib.Path(sys.modules[function.__module__].__file__ or "").name
        raise Refused(f"not implemented yet: write {name} in {file}") from None
    except Exception as e:  # a student's bug: say where, keep serving
        where = traceback.extract_tb(e.__traceback__)[-1]
        raise Refused(f"{name} raised {type(e).__name__}: {e} ({pathlib.Path(where.filename).name}, line {where.lineno})") from None


def _order(goal):
    """The goal's joint values in chain order (by name if it names them)."""
    names, values = goal.get("name") or [], [float(v) for v in goal.get("position", [])]
    if not names:
        if len(values) != len(JOINTS):
            raise Refused(f"expected {len(JOINTS)} positions ({', '.join(JOINTS)}), got {len(values)}")
        return values
    if len(names) != len(values):
        raise Refused(f"{len(names)} names but {len(values)} positions")
    by_name = dict(zip(names, values))
    for n in names:
        if n not in JOINTS:
            raise Refused(f"no joint `{n}` in the chain; its joints are: {', '.join(JOINTS)}")
    missing = [j for j in JOINTS if j not in by_name]
    if missing:
        raise Refused(f"joint `{missing[0]}` is missing from the goal")
    return [by_name[j] for j in JOINTS]


# rad or m: how far past a limit still counts as at it (an IK answer exactly at a limit
# comes out a rounding error past it).
LIMIT_SLACK = 1e-6


def _outside_limits(q):
    for name, v, lo, hi in zip(JOINTS, q, LOWER, UPPER):
        if not (lo - LIMIT_SLACK <= v <= hi + LIMIT_SLACK):
            return f"joint `{name}` = {v} is outside its limits [{lo}, {hi}]"
    return None


def _plan_fk(forward_kinematics, goal):
    q = _order(goal)
    if not all(math.isfinite(v) for v in q):
        raise Refused(f"the joint values {q} are not all finite")
    bad = _outside_limits(q)
    if bad:
        raise Refused(bad)
    return q, [], pose_from_matrix(_call(forward_kinematics, list(q)))


def _plan_ik(inverse_kinematics, goal, current):
    p = [float(v) for v in goal.get("position", [])]
    if len(p) != 3 or not all(math.isfinite(v) for v in p):
        raise Refused(f"the target position {p} is not three finite numbers")
    if goal.get("orientation") is not None:
        raise Refused("this node solves for a position only: leave `orientation` out")
    answer = _call(inverse_kinematics, list(p))
    solutions = []
    for k, s in enumerate(answer if answer is not None else []):
        try:
            s = [float(v) for v in s]
        except (TypeError, ValueError):
            raise Refused(f"inverse_kinematics: solution {k} is {s!r}, not a list of {len(JOINTS)} angles") from None
        if len(s) != len(JOINTS) or not all(math.isfinite(v) for v in s):
            raise Refused(f"inverse_kinematics: solution {k} = {s} is not {len(JOINTS)} finite angles")
        solutions.append(s)
    if not solutions:
        raise Refused("no solution: the target is out of reach")
    # Nearest to where the arm is first; the first within the limits is carried out.
    solutions.sort(key=lambda s: sum((a - b) ** 2 for a, b in zip(s, current)))
    inside = [s for s in solutions if _outside_limits(s) is None]
    if not inside:
        raise Refused(f"none of the {len(solutions)} solution(s) is within the joint limits: {_outside_limits(solutions[0])}")
    predicted = {"position": dict(zip("xyz", p)), "orientation": dict(ZERO_POSE["orientation"])}
    return inside[0], solutions, predicted


def _travel_time(current, goal):
    """s the slowest joint takes from `current` to `goal` at its velocity limit (0 if unknown)."""
    if not current:
        return 0.0
    return max((abs(b - a) / v for a, b, v in zip(current, goal, VELOCITY) if v), default=0.0)


class _Joints:
    """The latest P/joint_states, in chain order, and a way to wait for the next one."""

    def __init__(self):
        self.cond = threading.Condition()
        self.stamp, self.q, self.v, self.count = None, None, None, 0

    def on_sample(self, sample):
        try:
            m = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "JointState")
            idx = [m["name"].index(j) for j in JOINTS] if m.get("name") else list(range(len(JOINTS)))
            q = [m["position"][i] for i in idx]
            v = [m["velocity"][i] for i in idx] if len(m.get("velocity") or []) == len(m.get("position")) else [0.0] * len(q)
        except (braco_msgs.DecodeError, ValueError, KeyError, IndexError) as e:
            print(f"joint_states: dropped a message that did not decode: {e}", file=sys.stderr, flush=True)
            return
        with self.cond:
            self.stamp, self.q, self.v = m["stamp"], q, v
            self.count += 1
            self.cond.notify_all()

    def wait_next(self, seen, timeout):
        with self.cond:
            self.cond.wait_for(lambda: self.count > seen, timeout)
            return self.count, self.stamp, self.q, self.v


def _args():
    env = os.environ.get
    p = argparse.ArgumentParser(description="a braco FK/IK node")
    p.add_argument("--namespace", default=env("BRACO_NAMESPACE") or ROBOT["namespace"])
    p.add_argument("--connect", "-e", action="append", default=[e for e in (env("BRACO_CONNECT") or "").split(",") if e])
    p.add_argument("--mode", choices=["peer", "client"], default=env("BRACO_MODE"))
    p.add_argument("--no-multicast", action="store_true", default=bool(env("BRACO_NO_MULTICAST")))
    p.add_argument("--config", "-c", default=env("BRACO_ZENOH_CONFIG"), help="a Zenoh JSON5 file")
    return p.parse_args()


def _session_config(args):
    conf = zenoh.Config.from_file(args.config) if args.config else zenoh.Config()
    if args.mode:
        conf.insert_json5("mode", json.dumps(args.mode))
    if args.connect:
        conf.insert_json5("connect/endpoints", json.dumps(args.connect))
    if args.no_multicast:
        conf.insert_json5("scouting/multicast/enabled", "false")
    return conf


class _Served:
    """A node's life: the session from the flags and the environment, what it declares (its
    `declare` says so in a ready line), then `serve` until Ctrl-C."""

    def run(self):
        args = _args()
        self.ns = args.namespace.strip("/")
        with zenoh.open(_session_config(args)) as session:
            self.session = session
            print(self.declare(session, self.ns), flush=True)
            try:
                self.serve()
            except KeyboardInterrupt:
                pass

    def serve(self):
        """A node of queryables only: they answer on Zenoh's threads."""
        threading.Event().wait()


class _Node(_Served):
    def __init__(self, kind, goal_type, plan, forward):
        self.kind, self.goal_type, self.plan, self.forward = kind, goal_type, plan, forward
        self.goals = queue.Queue(maxsize=16)
        self.joints = _Joints()

    def on_goal(self, sample):
        try:
            self.goals.put_nowait(sample)
        except queue.Full:
            print(f"{self.kind}/goal: 16 goals waiting; dropped one", file=sys.stderr, flush=True)

    def declare(self, session, ns):
        self.results = session.declare_publisher(f"{ns}/{self.kind}/result", encoding=JSON)
        self.commands = [session.declare_publisher(f"{ns}/{c}/command", encoding=JSON) for c in CONTROLLERS]
        session.declare_subscriber(f"{ns}/joint_states", self.joints.on_sample)
        session.declare_subscriber(f"{ns}/{self.kind}/goal", self.on_goal)
        return f"{self.kind} node ready: goals on {ns}/{self.kind}/goal, results on {ns}/{self.kind}/result"

    def serve(self):
        while True:
            self.handle(self.goals.get())

    def reply(self, goal_id, status, message="", commanded=(), solutions=(), predicted=None, stamp=None, time_to_settle=0.0, q=None):
        measured = list(q) if q is not None else []
        reached, error = ZERO_POSE, 0.0
        if self.forward is not None and measured:
            try:
                reached = pose_from_matrix(self.forward(list(measured)))
            except Exception:  # the measured pose is extra; the result goes out without it
                reached = ZERO_POSE
            if predicted is not None:
                a, b = predicted["position"], reached["position"]
                error = math.dist((a["x"], a["y"], a["z"]), (b["x"], b["y"], b["z"]))
        result = {
            "stamp": stamp if stamp is not None else (self.joints.stamp or 0.0),
            "id": goal_id, "status": status, "message": message, "name": JOINTS,
            "commanded": list(commanded), "measured": measured,
            "predicted": predicted or ZERO_POSE, "reached": reached, "position_error": error,
            "time_to_settle": time_to_settle, "solutions": [list(s) for s in solutions],
        }
        self.results.put(json.dumps(result))
        line = f"{self.kind} goal {goal_id!r}: {status}" + (f" ({message})" if message else "")
        print(line, flush=True)

    def handle(self, sample):
        try:
            goal = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), self.goal_type)
            if not isinstance(goal, dict):
                raise braco_msgs.DecodeError(f"expected a {self.goal_type} object, got {goal!r}")
        except braco_msgs.DecodeError as e:
            return self.reply("", "rejected", f"the goal did not decode as a {self.goal_type}: {e}")
        gid = str(goal.get("id", ""))
        seen, stamp, current, _ = self.joints.wait_next(-1, 0)
        try:
            commanded, solutions, predicted = self.plan(goal, current or [0.0] * len(JOINTS))
        except Refused as e:
            return self.reply(gid, "rejected", str(e), q=current)
        started = stamp
        allowed = TIMEOUT + _travel_time(current, commanded)
        while True:
            for pub, v in zip(self.commands, commanded):  # again with every state: a lost command is made good
                pub.put(json.dumps({"data": v}))
            n, stamp, q, v = self.joints.wait_next(seen, SILENCE)
            if n == seen:
                return self.reply(gid, "timed_out", f"no joint_states for {SILENCE} s: is the simulator running?",
                                  commanded, solutions, predicted, q=q)
            seen = n
            started = stamp if started is None else started
            if not self.goals.empty():
                return self.reply(gid, "preempted", "replaced by a newer goal", commanded, solutions, predicted, stamp, q=q)
            there = all(abs(a - c) <= TOLERANCE for a, c in zip(q, commanded)) and all(abs(w) <= SETTLE_VELOCITY for w in v)
            if there:
                return self.reply(gid, "succeeded", "", commanded, solutions, predicted, stamp, stamp - started, q)
            if stamp - started > allowed:
                return self.reply(gid, "timed_out", f"not within {TOLERANCE} rad of the goal after {allowed:.1} s",
                                  commanded, solutions, predicted, stamp, stamp - started, q)


class _JacobianNode(_Node):
    """P/jacobian/compute and P/velocity/goal (see the module's text)."""

    def __init__(self, jacobian, manipulability, joint_velocities):
        super().__init__("velocity", "VelocityGoal", None, None)
        self.jacobian, self.manipulability, self.joint_velocities = jacobian, manipulability, joint_velocities

    def declare(self, session, ns):
        super().declare(session, ns)
        session.declare_queryable(f"{ns}/jacobian/compute", self.on_query)
        return f"jacobian node ready: {ns}/jacobian/compute, goals on {ns}/velocity/goal, results on {ns}/velocity/result"

    def on_query(self, query):
        q = []
        try:
            payload = query.payload.to_bytes() if query.payload is not None else b""
            goal = braco_msgs.decode(payload, str(query.encoding), "JointGoal")
            q = _order(goal)
            if not all(math.isfinite(v) for v in q):
                raise Refused(f"the joint values {q} are not all finite")
            j = matrix_from(_call(self.jacobian, list(q)))
            m = float(_call(self.manipulability, j))
            answer = {"name": JOINTS, "position": q, "matrix": [v for row in j for v in row], "manipulability": m, "message": ""}
        except (braco_msgs.DecodeError, Refused, TypeError, ValueError) as e:
            answer = {"name": JOINTS, "position": list(q), "matrix": [], "manipulability": 0.0, "message": str(e)}
        query.reply(query.key_expr, json.dumps(answer), encoding=JSON)

    def velocity_reply(self, goal_id, status, message, commanded, q, stamp=None):
        result = {
            "stamp": stamp if stamp is not None else (self.joints.stamp or 0.0),
            "id": goal_id, "status": status, "message": message, "name": JOINTS,
            "commanded": list(commanded), "measured": list(q or []), "predicted": ZERO_POSE, "reached": ZERO_POSE,
            "position_error": 0.0, "time_to_settle": 0.0, "solutions": [],
        }
        self.results.put(json.dumps(result))
        print(f"velocity goal {goal_id!r}: {status}" + (f" ({message})" if message else ""), flush=True)

    def step(self, q, v, dt):
        """The joints `dt` s on from `q` at the student's joint velocities for `v` m/s (Refused:
        the student's function stopped the arm, or a joint would pass its limit)."""
        j = matrix_from(_call(self.jacobian, list(q)))
        qdot = _call(self.joint_velocities, j, list(v))
        try:
            qdot = [float(w) for w in qdot]
        except (TypeError, ValueError):
            raise Refused(f"joint_velocities returned {qdot!r}, not {len(JOINTS)} numbers") from None
        if len(qdot) != len(JOINTS) or not all(math.isfinite(w) for w in qdot):
            raise Refused(f"joint_velocities returned {qdot}, not {len(JOINTS)} finite joint velocities")
        step = [a + w * dt for a, w in zip(q, qdot)]
        bad = _outside_limits(step)
        if bad:
            raise Refused(f"stopped at the joint limits: {bad}")
        return step

    def command(self, q):
        for pub, c in zip(self.commands, q):
            pub.put(json.dumps({"data": c}))

    def handle(self, sample):
        try:
            goal = braco_msgs.decode(sample.payload.to_bytes(), str(sample.encoding), "VelocityGoal")
            v = [float(x) for x in goal["linear"]]
            duration = float(goal["duration"])
            if len(v) != 3 or not all(math.isfinite(x) for x in v) or not (math.isfinite(duration) and duration >= 0):
                raise braco_msgs.DecodeError(f"linear {goal['linear']} and duration {goal['duration']} are not 3 finite m/s and a time")
        except (braco_msgs.DecodeError, KeyError, TypeError, ValueError) as e:
            return self.velocity_reply("", "rejected", f"the goal did not decode as a VelocityGoal: {e}", [], None)
        gid = str(goal.get("id", ""))
        seen, stamp, current, _ = self.joints.wait_next(-1, 0)
        if current is None:
            return self.velocity_reply(gid, "timed_out", "no joint_states yet: is the simulator running?", [], None)
        commanded, started, last, moved = list(current), stamp, stamp, False
        while True:
            n, stamp, q, _ = self.joints.wait_next(seen, SILENCE)
            if n == seen:
                return self.velocity_reply(gid, "timed_out", f"no joint_states for {SILENCE} s: is the simulator running?", commanded, q)
            seen = n
            if not self.goals.empty():
                return self.velocity_reply(gid, "preempted", "replaced by a newer goal", commanded, q, stamp)
            # The time up to this state, or to the end of the duration if it came later, in
            # steps of at most STEP, each with its own Jacobian: a node that was too slow to see
            # some states (a busy machine) commands the path a quick one does.
            end = min(stamp, started + duration)
            steps = max(1, math.ceil((end - last) / STEP - 1e-9))
            dt, last, before = (end - last) / steps, end, commanded
            try:
                for _ in range(steps):
                    commanded = self.step(commanded, v, dt)
                    moved = True
            except Refused as e:
                # Before the first step nothing moved (rejected); after it, the arm stops where it is.
                if commanded is not before:
                    self.command(commanded)
                return self.velocity_reply(gid, "aborted" if moved else "rejected", str(e), commanded, q, stamp)
            self.command(commanded)
            if stamp - started >= duration - 1e-9:
                return self.velocity_reply(gid, "succeeded", "", commanded, q, stamp)


class _TrajectoryNode(_Served):
    """P/trajectory/compute (see the module's text)."""

    def __init__(self, profiles):
        self.profiles = profiles

    def declare(self, session, ns):
        session.declare_queryable(f"{ns}/trajectory/compute", self.on_query)
        return f"trajectory node ready: {ns}/trajectory/compute"

    def samples(self, goal):
        profile = goal.get("profile")
        if profile not in self.profiles:
            raise Refused(f"no profile `{profile}`: cubic, quintic or trapezoidal")
        via = [[float(v) for v in q] for q in goal["via"]]
        if len(via) < 2 or any(len(q) != len(JOINTS) for q in via):
            raise Refused(f"via points of {len(JOINTS)} joints, at least two")
        dt = float(goal["dt"])
        if profile == "trapezoidal":
            answer = _call(self.profiles[profile], via, list(goal["max_velocity"]), list(goal["max_acceleration"]), dt)
        else:
            answer = _call(self.profiles[profile], via, [float(t) for t in goal["times"]], dt)
        points = []
        for k, sample in enumerate(answer or []):
            try:
                t, q, qd, qdd = sample
                point = {"positions": [float(v) for v in q], "velocities": [float(v) for v in qd],
                         "accelerations": [float(v) for v in qdd], "effort": [], "time_from_start": float(t)}
            except (TypeError, ValueError):
                raise Refused(f"{profile}: sample {k} is {sample!r}, not (t, q, qd, qdd)") from None
            points.append(point)
        return points

    def on_query(self, query):
        try:
            payload = query.payload.to_bytes() if query.payload is not None else b""
            goal = braco_msgs.decode(payload, str(query.encoding), "TrajectoryGoal")
            answer = {"stamp": 0.0, "joint_names": JOINTS, "points": self.samples(goal)}
            query.reply(query.key_expr, json.dumps(answer), encoding=JSON)
        except (braco_msgs.DecodeError, Refused, KeyError, TypeError, ValueError) as e:
            # An error reply: the caller reads its text.
            query.reply_err(str(e))


class _PlannerNode(_Served):
    """P/planner/plan (see the module's text)."""

    # s to wait for braco's kinematics node to answer a check.
    CHECK_TIMEOUT = 10.0

    def __init__(self, plan):
        self.plan, self.joints = plan, _Joints()

    def declare(self, session, ns):
        session.declare_subscriber(f"{ns}/joint_states", self.joints.on_sample)
        session.declare_queryable(f"{ns}/planner/plan", self.on_query)
        return f"planning node ready: {ns}/planner/plan (checks on {ns}/collision/check)"

    def check(self, configurations, motion):
        """braco's kinematics node's answer: one bool per configuration (or per motion)."""
        request = json.dumps({"configurations": [[float(v) for v in q] for q in configurations], "motion": motion})
        for reply in self.session.get(f"{self.ns}/collision/check", payload=request, encoding=JSON, timeout=self.CHECK_TIMEOUT):
            if reply.ok is None:
                raise Refused(f"{self.ns}/collision/check: {reply.err.payload.to_string()}")
            free = braco_msgs.decode(reply.ok.payload.to_bytes(), str(reply.ok.encoding), "CollisionReport")["free"]
            if len(free) != len(configurations) - (1 if motion else 0):
                raise Refused(f"{self.ns}/collision/check answered {len(free)} checks")
            return free
        raise Refused(f"no answer on {self.ns}/collision/check within {self.CHECK_TIMEOUT} s: is braco's kinematics node running (`braco launch`)?")

    def on_query(self, query):
        try:
            payload = query.payload.to_bytes() if query.payload is not None else b""
            goal = braco_msgs.decode(payload, str(query.encoding), "PlanGoal")
            try:
                target = [float(v) for v in goal.get("position") or []]
                start = [float(v) for v in goal.get("start") or []] or (self.joints.q or [])
            except (TypeError, ValueError):
                raise Refused(f"the start {goal.get('start')} or the goal {goal.get('position')} is not joint values") from None
            for what, q in (("goal", target), ("start", start)):
                if len(q) != len(JOINTS) or not all(math.isfinite(v) for v in q):
                    raise Refused(f"the {what} {q} is not {len(JOINTS)} finite joint values")
            checks = [0]

            def is_free(q):
                checks[0] += 1
                return self.check([q], False)[0]

            def motion_is_free(a, b):
                checks[0] += 1
                return self.check([a, b], True)[0]

            began = time.monotonic()
            path = _call(self.plan, list(start), list(target), is_free, motion_is_free, random.Random(int(goal.get("seed") or 0)))
            try:
                path = [[float(v) for v in q] for q in (path or [])]
            except (TypeError, ValueError):
                raise Refused(f"plan returned {path!r}, not a list of waypoints") from None
            if not path:
                raise Refused("no path")
            answer = {"stamp": self.joints.stamp or 0.0, "id": goal.get("id", ""), "status": "succeeded",
                      "message": f"{len(path)} waypoints, {checks[0]} checks", "name": JOINTS, "path": path,
                      "trajectory": {"stamp": 0.0, "joint_names": JOINTS, "points": []}, "iterations": checks[0],
                      "planning_time": time.monotonic() - began, "measured": []}
        except Refused as e:
            answer = {"stamp": self.joints.stamp or 0.0, "id": "", "status": "rejected", "message": str(e), "name": JOINTS, "path": [],
                      "trajectory": {"stamp": 0.0, "joint_names": JOINTS, "points": []}, "iterations": 0, "planning_time": 0.0, "measured": []}
        except braco_msgs.DecodeError as e:
            return query.reply_err(f"the request did not decode as a PlanGoal: {e}")
        query.reply(query.key_expr, json.dumps(answer), encoding=JSON)
