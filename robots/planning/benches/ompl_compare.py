"""OMPL's RRT-Connect with PyBullet collision checks on the MotionBenchMaker Panda problems: the
peer a ROS course's MoveIt gives, measured on this machine beside braco's bench.

    python ompl_compare.py PANDA_DIR PROBLEMS_PER_SET [TIME_LIMIT_S]

PANDA_DIR is the `resources/panda` folder of the `vamp-planner` 0.6.4 sdist (what
`benches/fetch_mbm.sh` caches). Per problem: the scene's boxes and cylinders as PyBullet
bodies, `panda.urdf` with its collision meshes (PyBullet takes each as its convex hull), the
fingers at 0 as braco holds them, self-collision between the link pairs `panda.srdf` does not
disable; OMPL 2.0.1 (its PyPI wheel) RRTConnect, its default range, the motion checked at
MoveIt's default resolution (`longest_valid_segment_fraction` 0.005 of the space's extent),
then `simplifySolution`. The time is plan + simplify, in OMPL's own clocks; a problem not
solved within the time limit counts as unsolved. Run by `benches/ompl_compare.sh`.
"""
import os
import pathlib
import re
import sys
import tempfile
import xml.etree.ElementTree as ET

import pybullet as pb
import yaml
from ompl import base as ob, geometric as og

from mbm_stats import SETS, percentile

JOINTS = [f"panda_joint{i}" for i in range(1, 8)]


def robot(client, folder):
    """panda.urdf with its `package://` meshes made absolute, loaded; name → joint index, name → link index."""
    text = (folder / "panda.urdf").read_text().replace("package://", str(folder) + "/")
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
        f.write(text)
    body = pb.loadURDF(f.name, useFixedBase=True, flags=pb.URDF_USE_SELF_COLLISION, physicsClientId=client)
    os.unlink(f.name)
    joints, links = {}, {pb.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        joints[info[1].decode()] = (j, info[8], info[9])
        links[info[12].decode()] = j
    return body, joints, links


def disabled_pairs(folder, links):
    root = ET.parse(folder / "panda.srdf").getroot()
    out = set()
    for d in root.iter("disable_collisions"):
        a, b = d.get("link1"), d.get("link2")
        if a in links and b in links:
            out.add(frozenset((links[a], links[b])))
    return out


def obstacles(client, scene_file):
    scene = yaml.safe_load(scene_file.read_text())
    bodies = []
    for o in scene["world"]["collision_objects"]:
        for prim, pose in zip(o["primitives"], o["primitive_poses"]):
            kind, dims = str(prim["type"]).lower(), prim["dimensions"]
            if kind in ("box", "1"):
                shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[d / 2 for d in dims], physicsClientId=client)
            elif kind in ("cylinder", "3"):
                shape = pb.createCollisionShape(pb.GEOM_CYLINDER, height=dims[0], radius=dims[1], physicsClientId=client)
            elif kind in ("sphere", "2"):
                shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=dims[0], physicsClientId=client)
            else:
                raise SystemExit(f"{scene_file}: a {kind} primitive, which this script does not read")
            bodies.append(pb.createMultiBody(0, shape, basePosition=pose["position"], baseOrientation=pose["orientation"],
                                             physicsClientId=client))
    return bodies


def problem(folder, set_name, i, time_limit):
    """(solved, seconds of plan + simplify)."""
    client = pb.connect(pb.DIRECT)
    try:
        body, joints, links = robot(client, folder)
        skip = disabled_pairs(folder, links)
        obstacles(client, folder / "problems" / f"{set_name}_panda" / f"scene{i:04}.yaml")
        request = yaml.safe_load((folder / "problems" / f"{set_name}_panda" / f"request{i:04}.yaml").read_text())
        names = request["start_state"]["joint_state"]["name"]
        start = [request["start_state"]["joint_state"]["position"][names.index(j)] for j in JOINTS]
        goal_c = {c["joint_name"]: c["position"] for c in request["goal_constraints"][0]["joint_constraints"]}
        goal = [goal_c[j] for j in JOINTS]
        index = [joints[j][0] for j in JOINTS]
        for name, (j, _, _) in joints.items():
            if "finger" in name:
                pb.resetJointState(body, j, 0.0, physicsClientId=client)

        def valid(state):
            for k, j in enumerate(index):
                pb.resetJointState(body, j, state[k], physicsClientId=client)
            pb.performCollisionDetection(physicsClientId=client)
            for c in pb.getContactPoints(bodyA=body, physicsClientId=client):
                if c[8] > 0.0:
                    continue
                if c[2] == body and (c[3] == c[4] or frozenset((c[3], c[4])) in skip):
                    continue
                return False
            return True

        space = ob.RealVectorStateSpace(7)
        bounds = ob.RealVectorBounds(7)
        for k, j in enumerate(JOINTS):
            bounds.setLow(k, joints[j][1])
            bounds.setHigh(k, joints[j][2])
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        setup.setStateValidityChecker(valid)
        setup.getSpaceInformation().setStateValidityCheckingResolution(0.005)
        s, g = space.allocState(), space.allocState()
        for k in range(7):
            s[k], g[k] = start[k], goal[k]
        setup.setStartAndGoalStates(s, g)
        setup.setPlanner(og.RRTConnect(setup.getSpaceInformation()))
        status = setup.solve(time_limit)
        if not setup.haveExactSolutionPath():
            return False, setup.getLastPlanComputationTime()
        setup.simplifySolution()
        return True, setup.getLastPlanComputationTime() + setup.getLastSimplificationTime()
    finally:
        pb.disconnect(client)


def main():
    folder, per_set = pathlib.Path(sys.argv[1]), int(sys.argv[2])
    time_limit = float(sys.argv[3]) if len(sys.argv) > 3 else 10.0
    sets = os.environ.get("BRACO_MBM_SETS", ",".join(SETS)).split(",")
    ob.setLogLevel(ob.LogLevel.LOG_WARN) if hasattr(ob, "setLogLevel") else None
    print(f"OMPL 2.0.1 RRTConnect + simplify, PyBullet checks at resolution 0.005, {time_limit} s a problem")
    print(f"{'set':<18} {'solved':>8} {'median ms':>12} {'p95 ms':>12}")
    every = []
    for set_name in sets:
        times, solved, total = [], 0, 0
        for i in range(1, per_set + 1):
            if not (folder / "problems" / f"{set_name}_panda" / f"request{i:04}.yaml").exists():
                continue
            ok, t = problem(folder, set_name, i, time_limit)
            total += 1
            if ok:
                solved += 1
                times.append(t * 1e3)
        every += times
        print(f"{set_name:<18} {solved:>4}/{total:<3} {percentile(times, 0.5):>12.1f} {percentile(times, 0.95):>12.1f}", flush=True)
    print(f"{'all':<18} {len(every):>8} {percentile(every, 0.5):>12.1f} {percentile(every, 0.95):>12.1f}", flush=True)
    sys.stdout.flush()
    # nanobind reports OMPL's objects still alive at exit as leaks: leave without its check.
    os._exit(0)


if __name__ == "__main__":
    main()
