# The demo's controllers: the paper's layout (config/arm_model_control.yaml) with gains that
# settle arm_model within 1 mrad in under 2 s of simulated time, helped by gravity
# compensation (a braco option: the static gravity load of the current pose is added to the
# PID's effort). With the paper's own gains (p 100, d 10, and no i_clamp, so no integral) the
# arm sags under gravity: see tests/control_closed_loop.rs.
arm_model:
  joint_state_controller:
    type: joint_state_controller/JointStateController
    publish_rate: 50

  joint1_position_controller:
    type: effort_controllers/JointPositionController
    joint: base_to_00
    pid: {p: 3000.0, i: 0.0, d: 700.0}
    gravity_compensation: true
  joint2_position_controller:
    type: effort_controllers/JointPositionController
    joint: 00_to_01
    pid: {p: 3000.0, i: 0.0, d: 700.0}
    gravity_compensation: true
  joint3_position_controller:
    type: effort_controllers/JointPositionController
    joint: 01_to_02
    pid: {p: 3000.0, i: 0.0, d: 700.0}
    gravity_compensation: true
