"""{{NAME}}: the forward kinematics node of {{ROBOT}} (angles in, pose out, arm moved).

Write `forward_kinematics` below; braco_node.py does the rest (README.md says how to run
and grade it).
"""

from braco_node import Refused, serve_fk  # noqa: F401 (raise Refused("why") to refuse a goal)

# The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS}}


def forward_kinematics(q):
    """The pose of `{{TIP}}` in `{{ROOT}}` for joint angles q = [{{Q_NAMES}}] (rad).

    Return the 4x4 homogeneous transform (a list of 4 rows of 4 numbers, or a numpy array):
    the product of your Denavit-Hartenberg transforms, one per joint, metres and radians.
    """
    raise NotImplementedError


if __name__ == "__main__":
    serve_fk(forward_kinematics)
