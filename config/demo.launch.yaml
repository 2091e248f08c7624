# The built-in demo, what `braco launch` runs with no file.
# robot: a built-in robot (arm_model, ur5, panda) or a .urdf/.xacro path.
# namespace: prefix of every key; default: the URDF's gazebo robotNamespace, else the robot's name.
robot: arm_model
nodes:
  # FK and IK services (fk/compute, ik/solve) and ee_pose from joint_states.
  - name: kinematics
    node: kinematics
