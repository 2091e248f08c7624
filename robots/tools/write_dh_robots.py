"""Writes robots/descriptions/ur5/urdf/ur5.urdf and robots/descriptions/panda/urdf/panda.urdf from published data.

Run from the repository root: python3 robots/tools/write_dh_robots.py
Every number's source is written as a comment in the URDF it produces.
"""
import math
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1] / "descriptions"


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def mat_vec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def f(x):
    return f"{x:.10g}"


def cylinder_inertia(m, r, length, axis):
    """Solid cylinder about its centre: I_axis = m r²/2, I_perp = m (3r² + l²)/12."""
    along = m * r * r / 2
    perp = m * (3 * r * r + length * length) / 12
    d = [perp, perp, perp]
    d["xyz".index(axis)] = along
    return d


def ur5():
    # Universal Robots, "DH parameters for calculations of kinematics and dynamics"
    # (UR5 / CB3): standard DH, m and rad.
    d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    a = [0, -0.425, -0.39225, 0, 0, 0]
    alpha = [math.pi / 2, 0, 0, math.pi / 2, -math.pi / 2, 0]
    # Same source: link masses (kg) and centres of mass in DH frame i (m).
    mass = [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]
    com = [[0, -0.02561, 0.00193], [0.2125, 0, 0.11336], [0.15, 0, 0.0265],
           [0, -0.0018, 0.01634], [0, 0.0018, 0.01634], [0, 0, -0.001159]]
    # UR publishes no inertia tensors. As ur_description does, each link is taken as a solid
    # cylinder (radius, length, axis in the braco link frame): an approximation.
    cyl = [(0.06, 0.15, "z"), (0.06, 0.56, "x"), (0.06, 0.5, "x"), (0.06, 0.12, "z"), (0.06, 0.12, "z"), (0.0375, 0.0345, "z")]
    # Limits: UR5 user manual, ±2π for every joint; 150/150/150/28/28/28 N·m (ur_description);
    # 3.15 rad/s for every joint (ur_description's ur5 defaults).
    effort = [150, 150, 150, 28, 28, 28]
    names = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    links = ["base_link", "shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"]
    out = ['<?xml version="1.0"?>',
           '<!-- UR5, written by robots/tools/write_dh_robots.py from published data.',
           '     Kinematics: Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5):',
           '       d = 0.089159, 0, 0, 0.10915, 0.09465, 0.0823 m; a = 0, -0.425, -0.39225, 0, 0, 0 m;',
           '       alpha = pi/2, 0, 0, pi/2, -pi/2, 0 rad (standard DH).',
           '     The frame of link i is DH frame i-1 turned by q_i, so joint i+1 sits at',
           '     xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0) and every joint turns about its own z.',
           '     Masses and centres of mass: same source. Inertias: solid cylinders (UR gives none),',
           '     as in ur_description. Limits: UR5 manual (+-2 pi), efforts and velocities from ur_description. -->',
           '<robot name="ur5">',
           f'  <link name="{links[0]}">',
           '    <visual><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.075" length="0.06"/></geometry>'
           '<material name="ur_grey"><color rgba="0.7 0.7 0.7 1"/></material></visual>',
           '  </link>']
    for i in range(6):
        # Joint i+1 origin in link i frame: the DH transform of joint i at q = 0.
        if i == 0:
            xyz, rpy = [0, 0, 0], [0, 0, 0]
        else:
            xyz, rpy = [a[i - 1], 0, d[i - 1]], [alpha[i - 1], 0, 0]
        # Centre of mass given in DH frame i+1 ... = link frame · Tz(d)Tx(a)Rx(alpha).
        c = mat_vec(rx(alpha[i]), com[i])
        c = [c[0] + a[i], c[1], c[2] + d[i]]
        r, length, axis = cyl[i]
        ix = cylinder_inertia(mass[i], r, length, axis)
        out += [f'  <joint name="{names[i]}" type="revolute">',
                f'    <parent link="{links[i]}"/><child link="{links[i + 1]}"/>',
                f'    <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="{f(rpy[0])} {f(rpy[1])} {f(rpy[2])}"/>',
                '    <axis xyz="0 0 1"/>',
                f'    <limit lower="{f(-2 * math.pi)}" upper="{f(2 * math.pi)}" effort="{effort[i]}" velocity="3.15"/>',
                '    <dynamics damping="0.0" friction="0.0"/>',
                '  </joint>',
                f'  <link name="{links[i + 1]}">',
                '    <inertial>',
                f'      <origin xyz="{f(c[0])} {f(c[1])} {f(c[2])}" rpy="0 0 0"/>',
                f'      <mass value="{mass[i]}"/>',
                f'      <inertia ixx="{f(ix[0])}" ixy="0" ixz="0" iyy="{f(ix[1])}" iyz="0" izz="{f(ix[2])}"/>',
                '    </inertial>',
                f'    <visual><origin xyz="{f(c[0])} {f(c[1])} {f(c[2])}"/><geometry><sphere radius="{r}"/></geometry>'
                '<material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>',
                f'    <collision><origin xyz="{f(c[0])} {f(c[1])} {f(c[2])}"/><geometry><sphere radius="{r}"/></geometry></collision>',
                '  </link>']
    out += ['  <joint name="flange_joint" type="fixed">',
            '    <parent link="wrist_3_link"/><child link="tool0"/>',
            f'    <origin xyz="{f(a[5])} 0 {f(d[5])}" rpy="{f(alpha[5])} 0 0"/>',
            '  </joint>',
            '  <link name="tool0"/>']
    out += ros_control_tail(names, "ur5")
    (ROOT / "ur5/urdf/ur5.urdf").write_text("\n".join(out))


def ros_control_tail(joints, namespace):
    """A transmission per joint (an effort interface, as gazebo_ros_control reads it), the
    plugin with the robot's namespace, and the end of the file."""
    out = []
    for n in joints:
        out += [f'  <transmission name="{n}_trans"><type>transmission_interface/SimpleTransmission</type>',
                f'    <joint name="{n}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>',
                f'    <actuator name="{n}_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>']
    return out + [f'  <gazebo><plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so"><robotNamespace>/{namespace}</robotNamespace></plugin></gazebo>',
                  '</robot>', '']


def panda():
    # Joint origins (xyz, rpy): franka_description, panda_arm.xacro (panda_joint1..8);
    # they are Franka's modified DH table (docs: "Denavit-Hartenberg parameters").
    h = math.pi / 2
    origins = [([0, 0, 0.333], [0, 0, 0]), ([0, 0, 0], [-h, 0, 0]), ([0, -0.316, 0], [h, 0, 0]),
               ([0.0825, 0, 0], [h, 0, 0]), ([-0.0825, 0.384, 0], [-h, 0, 0]), ([0, 0, 0], [h, 0, 0]),
               ([0.088, 0, 0], [h, 0, 0]), ([0, 0, 0.107], [0, 0, 0])]
    # Limits: libfranka / Franka docs "Limits for Panda": position (rad), velocity (rad/s), torque (N·m).
    qmin = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
    qmax = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
    vmax = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
    tau = [87, 87, 87, 87, 12, 12, 12]
    # Inertials (mass kg, com m, [ixx ixy ixz iyy iyz izz] kg·m² about the com, link frame):
    # C. Gaz et al., "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of
    # Feasible Parameters Using Penalty-Based Optimization", IEEE RA-L 4(4), 2019, as published
    # in franka_description's inertials. Link 0: same source (MuJoCo Menagerie's panda).
    inertials = [
        (0.629769, [-0.041018, -0.00014, 0.049974], [0.00315, 8.2904e-07, 0.00015, 0.00388, 8.2299e-06, 0.004285]),
        (4.970684, [0.003875, 0.002081, -0.04762], [0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117]),
        (0.646926, [-0.003141, -0.02872, 0.003495], [0.007962, -0.003925, 0.010254, 0.02811, 0.000704, 0.025995]),
        (3.228604, [0.027518, 0.039252, -0.066502], [0.037242, -0.004761, -0.011396, 0.036155, -0.012805, 0.01083]),
        (3.587895, [-0.05317, 0.104419, 0.027454], [0.025853, 0.007796, -0.001332, 0.019552, 0.008641, 0.028323]),
        (1.225946, [-0.011953, 0.041065, -0.038437], [0.035549, -0.002117, -0.004037, 0.029474, 0.000229, 0.008627]),
        (1.666555, [0.060149, -0.014117, -0.010517], [0.001964, 0.000109, -0.001158, 0.004354, 0.000341, 0.005433]),
        (0.735522, [0.010517, -0.004252, 0.061597], [0.012516, -0.000428, -0.001196, 0.010027, -0.000741, 0.004815]),
    ]
    out = ['<?xml version="1.0"?>',
           '<!-- Franka Emika Panda (arm only, no hand), written by robots/tools/write_dh_robots.py.',
           '     Joint origins: franka_description panda_arm.xacro (= Franka modified DH: d1 = 0.333, d3 = 0.316,',
           '     a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088, flange d = 0.107 m).',
           '     Limits: Franka documentation, "Limits for Panda".',
           '     Inertials: Gaz et al., IEEE RA-L 4(4) 2019 (identified, physically feasible).',
           '     Visuals: spheres at each centre of mass (no meshes shipped). -->',
           '<robot name="panda">']
    for i in range(8):
        m, c, I = inertials[i]
        out += [f'  <link name="panda_link{i}">',
                '    <inertial>',
                f'      <origin xyz="{c[0]} {c[1]} {c[2]}" rpy="0 0 0"/>',
                f'      <mass value="{m}"/>',
                f'      <inertia ixx="{I[0]}" ixy="{I[1]}" ixz="{I[2]}" iyy="{I[3]}" iyz="{I[4]}" izz="{I[5]}"/>',
                '    </inertial>',
                f'    <visual><origin xyz="{c[0]} {c[1]} {c[2]}"/><geometry><sphere radius="0.06"/></geometry>'
                '<material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>',
                f'    <collision><origin xyz="{c[0]} {c[1]} {c[2]}"/><geometry><sphere radius="0.06"/></geometry></collision>',
                '  </link>']
        if i < 7:
            (xyz, rpy) = origins[i]
            out += [f'  <joint name="panda_joint{i + 1}" type="revolute">',
                    f'    <parent link="panda_link{i}"/><child link="panda_link{i + 1}"/>',
                    f'    <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="{f(rpy[0])} {f(rpy[1])} {f(rpy[2])}"/>',
                    '    <axis xyz="0 0 1"/>',
                    f'    <limit lower="{qmin[i]}" upper="{qmax[i]}" effort="{tau[i]}" velocity="{vmax[i]}"/>',
                    '  </joint>']
    xyz, rpy = origins[7]
    out += ['  <link name="panda_link8"/>',
            '  <joint name="panda_joint8" type="fixed">',
            '    <parent link="panda_link7"/><child link="panda_link8"/>',
            f'    <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="0 0 0"/>',
            '  </joint>']
    # Where the simulator starts: Franka's "ready" pose (MoveIt's panda_moveit_config SRDF,
    # group_state "ready"; franka_ros's default initial joint positions), given as ROS 2 gives
    # it, a <ros2_control> initial_value. All zero is outside joint 4's limits, and there the
    # arm stands straight up: joints 1, 3, 5 and 7 turn about one vertical line, with so little
    # inertia about it that the effort PIDs chatter between their limits in real-time mode.
    ready = [0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4]
    out += ['  <ros2_control name="panda_start" type="system">']
    for i, q in enumerate(ready):
        out += [f'    <joint name="panda_joint{i + 1}"><command_interface name="effort"/>'
                f'<state_interface name="position"><param name="initial_value">{f(q)}</param></state_interface>'
                '<state_interface name="velocity"/></joint>']
    out += ['  </ros2_control>']
    out += ros_control_tail([f"panda_joint{i}" for i in range(1, 8)], "panda")
    (ROOT / "panda/urdf/panda.urdf").write_text("\n".join(out))


if __name__ == "__main__":
    ur5()
    panda()
