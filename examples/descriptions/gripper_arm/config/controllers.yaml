# ROS 2 controllers of the gripper arm, as gazebo_ros2_control reads them; braco loads the
# file unchanged. The arm's joints take positions (the simulator's position interface), the
# gripper a position with a result.
controller_manager:
  ros__parameters:
    update_rate: 1000  # Hz

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    arm_controller:
      type: position_controllers/JointGroupPositionController

    gripper_controller:
      type: position_controllers/GripperActionController

joint_state_broadcaster:
  ros__parameters:
    update_rate: 50

arm_controller:
  ros__parameters:
    joints:
      - joint1
      - joint2
      - joint3

gripper_controller:
  ros__parameters:
    joint: finger_left_joint
    goal_tolerance: 0.001
