"""MuJoCo's side of benches/step_vs_mujoco.rs: step time and an unactuated swing.

    python mujoco_swing.py URDF DT STEPS q1,q2,...

Prints JSON: {"us_per_step_euler", "us_per_step_rk4", "trajectory": [[q...], ...],
"trajectory_euler"}: the RK4 and the Euler trajectories, sampled every step. Needs
`pip install mujoco` (MuJoCo loads URDF itself).

The step times come from `mujoco.rollout`, MuJoCo's own C loop (the best of 3 runs), so no
Python overhead is counted; the trajectory comes from a Python loop of `mj_step`.
"""
import json
import re
import sys
import time

import mujoco
import mujoco.rollout
import numpy


def model(path, dt, integrator):
    xml = open(path).read()
    # Keep every link a body; no visuals or collisions (the swing is in free space);
    # the URDF's inertias as they are.
    xml = re.sub(r"<collision>.*?</collision>", "", xml, flags=re.S)
    xml = xml.replace(
        "</robot>",
        '<mujoco><compiler discardvisual="true" fusestatic="false" balanceinertia="false"/></mujoco></robot>',
        1,
    )
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.timestep = dt
    m.opt.integrator = integrator
    m.opt.gravity[:] = [0, 0, -9.80665]
    m.dof_damping[:] = 0
    m.dof_armature[:] = 0
    return m


def main():
    path, dt, steps, q0 = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), [float(x) for x in sys.argv[4].split(",")]
    out = {}
    for name, integ in [("euler", mujoco.mjtIntegrator.mjINT_EULER), ("rk4", mujoco.mjtIntegrator.mjINT_RK4)]:
        m = model(path, dt, integ)
        d = mujoco.MjData(m)
        d.qpos[: len(q0)] = q0
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state0 = numpy.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state0, spec)
        best = float("inf")
        for _ in range(3):
            t = time.perf_counter()
            mujoco.rollout.rollout(m, d, state0, nstep=steps)
            best = min(best, time.perf_counter() - t)
        out[f"us_per_step_{name}"] = best / steps * 1e6
        mujoco.mj_setState(m, d, state0, spec)
        traj = [list(d.qpos)]
        for _ in range(steps):
            mujoco.mj_step(m, d)
            traj.append(list(d.qpos))
        out["trajectory" if name == "rk4" else "trajectory_euler"] = traj
    print(json.dumps(out))


if __name__ == "__main__":
    main()
