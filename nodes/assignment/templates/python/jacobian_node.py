"""{{NAME}}: the Jacobian node of {{ROBOT}} (its Jacobian at any joints, and the tip moved along
a straight line at a speed by resolved rate).

Write `jacobian`, `manipulability` and `joint_velocities` below; braco_node.py does the rest
(README.md says how to run and grade it).
"""

from braco_node import MIN_MANIPULABILITY, Refused, serve_jacobian  # noqa: F401

# The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS}}


def jacobian(q):
    """The geometric Jacobian of `{{TIP}}` in `{{ROOT}}` at q = [{{Q_NAMES}}] (rad).

    6 rows: the tip's linear velocity x, y, z (m/s), then its angular velocity x, y, z
    (rad/s), both in `{{ROOT}}` (the base frame); {{DOF}} columns, one per joint, per rad/s
    of that joint. A revolute joint k whose axis is the unit vector z_k through the point
    p_k (both in the base frame) has the column [z_k × (p_tip − p_k), z_k].

    Return 6 lists of {{DOF}} numbers (or a 6 × {{DOF}} numpy array).
    """
    raise NotImplementedError


def manipulability(J):
    """Yoshikawa's manipulability of the linear rows: sqrt(det(Jv Jvᵀ)), Jv the first 3 rows
    of J. It is 0 at a singularity (the arm stretched, or the tip on the first axis)."""
    raise NotImplementedError


def joint_velocities(J, v):
    """The joint velocities (rad/s, one per joint) that move the tip at v = [vx, vy, vz] (m/s,
    base frame): resolved rate, q̇ = Jv⁺ v with Jv⁺ the pseudo-inverse of the linear rows
    (for {{DOF}} joints: Jvᵀ (Jv Jvᵀ)⁻¹).

    Near a singularity, q̇ grows without bound: when manipulability(J) is below
    MIN_MANIPULABILITY, raise Refused("why") instead, and the arm stops where it is.
    braco_node.py calls this at every joint state (50 Hz) and integrates q̇ into the
    position controllers' commands.
    """
    raise NotImplementedError


if __name__ == "__main__":
    serve_jacobian(jacobian, manipulability, joint_velocities)
