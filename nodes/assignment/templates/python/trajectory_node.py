"""{{NAME}}: the trajectory node of {{ROBOT}} (joint-space trajectories through via points:
cubic, quintic, trapezoidal velocity).

Write `cubic`, `quintic` and `trapezoidal` below; braco_node.py does the rest (README.md says
how to run and grade it). Each returns the trajectory sampled every `dt` seconds, from t = 0
to its end: a list of samples `(t, q, qd, qdd)`, with q the joints (rad), qd their velocities
(rad/s) and qdd their accelerations (rad/s²), one value per joint. It starts at via[0] and
ends at via[-1], at rest at both ends.
"""

from braco_node import Refused, serve_trajectory  # noqa: F401 (raise Refused("why") to refuse a request)

# The joints, root to tip (rad), and their limits:
{{JOINT_COMMENTS}}


def cubic(via, times, dt):
    """A cubic polynomial per segment: joint values via[i] at times[i] (s), velocity
    continuous at the via points (your choice of velocity there; 0 at both ends)."""
    raise NotImplementedError


def quintic(via, times, dt):
    """A quintic polynomial per segment: via[i] at times[i], velocity and acceleration
    continuous at the via points (0 at both ends)."""
    raise NotImplementedError


def trapezoidal(via, max_velocity, max_acceleration, dt):
    """Rest to rest through each via point, each segment a trapezoidal velocity profile (or a
    triangle when a joint cannot reach its limit), every joint finishing the segment together,
    as fast as the limits allow: the slowest joint at max_velocity and max_acceleration
    (rad/s and rad/s², one per joint)."""
    raise NotImplementedError


if __name__ == "__main__":
    serve_trajectory(cubic, quintic, trapezoidal)
