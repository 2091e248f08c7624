# Position controllers for the built-in UR5 (6-DOF): one PID per joint with gravity
# compensation. Each joint's gains follow the inertia it moves (d = 2·sqrt(p·I) for about
# critical damping, and d·dt/I well under 1 for a stable 1 ms step: the last wrist moves only
# 1.3e-4 kg·m², so its gains are tiny). Gains chosen so that a 0.2 rad step of every joint at once settles within
# 1 mrad in under 1 s of simulated time (0.48 s measured) without saturating for long (shoulder and elbow
# efforts are limited to 150 N·m, the wrists to 28 N·m by the URDF): see
# nodes/control/tests/controllers_with_the_simulator.rs.
ur5:
  joint_state_controller:
    type: joint_state_controller/JointStateController
    publish_rate: 50

  joint1_position_controller:
    type: effort_controllers/JointPositionController
    joint: shoulder_pan_joint
    pid: {p: 800, i: 0.0, d: 80}
    gravity_compensation: true
  joint2_position_controller:
    type: effort_controllers/JointPositionController
    joint: shoulder_lift_joint
    pid: {p: 800, i: 0.0, d: 80}
    gravity_compensation: true
  joint3_position_controller:
    type: effort_controllers/JointPositionController
    joint: elbow_joint
    pid: {p: 600, i: 0.0, d: 60}
    gravity_compensation: true
  joint4_position_controller:
    type: effort_controllers/JointPositionController
    joint: wrist_1_joint
    pid: {p: 100, i: 0.0, d: 2.5}
    gravity_compensation: true
  joint5_position_controller:
    type: effort_controllers/JointPositionController
    joint: wrist_2_joint
    pid: {p: 100, i: 0.0, d: 1.0}
    gravity_compensation: true
  joint6_position_controller:
    type: effort_controllers/JointPositionController
    joint: wrist_3_joint
    pid: {p: 5, i: 0.0, d: 0.05}
    gravity_compensation: true
