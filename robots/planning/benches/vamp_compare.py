"""VAMP's RRT-Connect and simplify on the MotionBenchMaker Panda problems, with VAMP's own
settings, spheres and scene conversion: the peer of the issue's "at most 2x VAMP", measured on
this machine beside braco's bench.

    python vamp_compare.py PANDA_DIR PROBLEMS_PER_SET

PANDA_DIR is the `resources/panda` folder of the `vamp-planner` 0.6.4 sdist (what
`benches/fetch_mbm.sh` caches). Each problem's scene and request YAML go through VAMP's own
`load_moveit_yaml_scene` and `load_moveit_yaml_request` (its `problem_tar_to_pkl_json.py`) and
`vamp.problem_dict_to_vamp`; the planner is `vamp.configure_robot_and_planner_with_kwargs("panda",
"rrtc")` with its defaults and the Halton sampler reset per problem, as VAMP's
`scripts/evaluate_mbm.py` runs it. The time is plan + simplify in VAMP's own clocks (its results'
nanoseconds); the path length is the simplified path's, the sum of its motions' joint-space
Euclidean lengths (VAMP's `cost`, braco's `path_length`). Medians and p95 by braco's bench's
rule (`mbm_stats.percentile`). A problem whose start or goal VAMP finds in collision is left
out, as VAMP's own dataset marks it invalid. Run by `benches/vamp_compare.sh`, which builds
VAMP.
"""
import pathlib
import sys

import yaml

import vamp
from problem_tar_to_pkl_json import load_moveit_yaml_request, load_moveit_yaml_scene

from mbm_stats import SETS, percentile


def main(folder, per_set):
    folder = pathlib.Path(folder)
    panda, planner, plan_settings, simplify_settings = vamp.configure_robot_and_planner_with_kwargs("panda", "rrtc")
    sampler = panda.halton()
    joints = panda.joint_names()
    print("VAMP 0.6.4, RRTConnect + simplify, its defaults, ms (its own clocks)")
    print("| set | solved | median | p95 | plan median | simplify median | path length median (rad) |")
    print("|---|---|---|---|---|---|---|")
    everything, every_length = [], []
    for name in SETS:
        totals, plans, simplifies, lengths, solved, valid = [], [], [], [], 0, 0
        for i in range(1, per_set + 1):
            base = folder / "problems" / f"{name}_panda"
            scene = load_moveit_yaml_scene(yaml.safe_load((base / f"scene{i:04d}.yaml").read_text()))
            request = load_moveit_yaml_request(yaml.safe_load((base / f"request{i:04d}.yaml").read_text()), joints)
            problem = {**scene, **request, "problem": name, "index": i}
            env = vamp.problem_dict_to_vamp(problem)
            if not (panda.validate(problem["start"], env) and any(panda.validate(g, env) for g in problem["goals"])):
                continue
            valid += 1
            sampler.reset()
            result = planner(problem["start"], problem["goals"], env, plan_settings, sampler)
            if not result.solved:
                continue
            simple = panda.simplify(result.path, env, simplify_settings, sampler)
            solved += 1
            plans.append(result.nanoseconds / 1e6)
            simplifies.append(simple.nanoseconds / 1e6)
            totals.append((result.nanoseconds + simple.nanoseconds) / 1e6)
            lengths.append(simple.path.cost())
        everything += totals
        print(f"| {name} | {solved}/{valid} | {percentile(totals, 0.5):.3f} | {percentile(totals, 0.95):.3f} "
              f"| {percentile(plans, 0.5):.3f} | {percentile(simplifies, 0.5):.3f} | {percentile(lengths, 0.5):.3f} |", flush=True)
        every_length += lengths
    print(f"| all | {len(everything)} | {percentile(everything, 0.5):.3f} | {percentile(everything, 0.95):.3f} | | "
          f"| {percentile(every_length, 0.5):.3f} |")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
