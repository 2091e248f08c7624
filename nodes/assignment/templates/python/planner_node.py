"""{{NAME}}: the planner of {{ROBOT}} (a path around the scene's obstacles, in joint space).

Write `plan` below; braco_node.py does the rest (README.md says how to run and grade it).
"""

from braco_node import Refused, serve_planner  # noqa: F401 (raise Refused("why") to say there is no path)

# The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS}}


def plan(start, goal, is_free, motion_is_free, rng):
    """A collision-free path from `start` to `goal` (joint values, rad): a list of waypoints,
    `start` first and `goal` last; the arm moves straight in joint space between two.

    is_free(q): whether the arm at q touches nothing (the scene's obstacles, the floor,
    itself), as braco's kinematics node checks it. motion_is_free(a, b): whether the whole
    straight motion from a to b is free. rng: a random.Random seeded by the request (the same
    request, the same path). An RRT (or RRT-Connect) with these two is the classic answer;
    `raise Refused("why")` when you find no path.
    """
    raise NotImplementedError


if __name__ == "__main__":
    serve_planner(plan)
