# arm_model with one trajectory controller for the whole arm (the paper's "trajectory
# planning" future work): effort_controllers/JointTrajectoryController, as ros_controllers
# configure it. Send a JointTrajectory to arm_model/arm_controller/command; the result comes
# on arm_model/arm_controller/result (examples/python/follow_trajectory.py does both).
arm_model:
  joint_state_controller:
    type: joint_state_controller/JointStateController
    publish_rate: 50

  arm_controller:
    type: effort_controllers/JointTrajectoryController
    joints: [base_to_00, 00_to_01, 01_to_02]
    gravity_compensation: true
    gains:
      base_to_00: {p: 3000.0, i: 0.0, d: 700.0}
      00_to_01: {p: 3000.0, i: 0.0, d: 700.0}
      01_to_02: {p: 3000.0, i: 0.0, d: 700.0}
    constraints:
      goal_time: 2.0
      stopped_velocity_tolerance: 0.01
      base_to_00: {trajectory: 0.1, goal: 0.002}
      00_to_01: {trajectory: 0.1, goal: 0.002}
      01_to_02: {trajectory: 0.1, goal: 0.002}
    state_publish_rate: 25
