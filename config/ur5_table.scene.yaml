# A table in front of the UR5 (its arm reaches along -x at zero pan) and a box on it.
# braco's scene file: obstacles in the robot's root frame, m and rad; shapes as a URDF writes
# them; the floor (z = 0) is in the scene unless `ground: false`.
objects:
  - name: table
    box: {size: [0.5, 1.0, 0.04]}
    xyz: [-0.55, 0.0, 0.18]
  - name: box
    box: {size: [0.12, 0.12, 0.25]}
    xyz: [-0.5, 0.0, 0.325]
