# Position controllers for the built-in Franka Panda (7-DOF): one PID per joint with
# gravity compensation. Gains chosen so that a 0.2 rad step of every joint at once settles
# within 1 mrad in under 1 s of simulated time (0.54 s measured) (efforts limited to 87 N·m for joints 1-4 and
# 12 N·m for 5-7 by the URDF): see nodes/control/tests/controllers_with_the_simulator.rs.
panda:
  joint_state_controller:
    type: joint_state_controller/JointStateController
    publish_rate: 50

  joint1_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint1
    pid: {p: 600, i: 0.0, d: 50}
    gravity_compensation: true
  joint2_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint2
    pid: {p: 600, i: 0.0, d: 50}
    gravity_compensation: true
  joint3_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint3
    pid: {p: 600, i: 0.0, d: 50}
    gravity_compensation: true
  joint4_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint4
    pid: {p: 600, i: 0.0, d: 50}
    gravity_compensation: true
  joint5_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint5
    pid: {p: 60, i: 0.0, d: 4}
    gravity_compensation: true
  joint6_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint6
    pid: {p: 60, i: 0.0, d: 4}
    gravity_compensation: true
  joint7_position_controller:
    type: effort_controllers/JointPositionController
    joint: panda_joint7
    pid: {p: 40, i: 0.0, d: 2}
    gravity_compensation: true
