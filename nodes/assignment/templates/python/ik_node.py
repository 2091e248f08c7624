"""{{NAME}}: the inverse kinematics node of {{ROBOT}} (a position in, every solution out, arm moved).

Write `inverse_kinematics` below; braco_node.py does the rest (README.md says how to run
and grade it).
"""

from braco_node import Refused, serve_ik  # noqa: F401 (raise Refused("why") to refuse a goal)

# The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS}}


def inverse_kinematics(position):
    """Every set of joint angles [{{Q_NAMES}}] (rad) that puts `{{TIP}}` at `position`.

    position = [x, y, z] in metres, in `{{ROOT}}`. Return a list of solutions (one per
    branch: shoulder left or right, elbow up or down), each a list of {{DOF}} angles within
    the limits above, each checked by your forward kinematics. An empty list (or
    `raise Refused("why")`) says the target cannot be reached; braco_node.py then refuses it.
    The solution nearest to the arm's current joints is carried out.
    """
    raise NotImplementedError


if __name__ == "__main__":
    serve_ik(inverse_kinematics)
