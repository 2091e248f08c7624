# braco launch examples/descriptions/gripper_arm/launch/gripper_arm.launch.yaml --spawn
# The gripper arm in the simulator, its ROS 2 controllers, and the FK/IK node.
robot: ../urdf/gripper_arm.urdf.xacro
robot_args: {hand: "true"}
nodes:
  - name: sim
    node: sim
    params: {mode: realtime, initial: [0.0, 0.3, 0.6, 0.0]}
  - name: controller_manager
    node: controller_manager
    params: {controllers: ../config/controllers.yaml}
  - name: kinematics
    node: kinematics
