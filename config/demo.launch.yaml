# The built-in demo, what `braco launch` runs with no file.
# robot: a built-in robot (arm_model, ur5, panda) or a .urdf/.xacro path (relative to this file).
# namespace: prefix of every key; default: the URDF's gazebo robotNamespace, else the robot's name.
# A node may add `restart: on-failure`: it then runs in a process of its own, started again
# whenever it dies (see README, "When a node dies"); default `never`, a task of this process.
robot: arm_model
nodes:
  # Physics at 1 kHz in real time: hardware/state, hardware/effort, tf, clock, sim/reset|pause|step.
  - name: sim
    node: sim
    params:
      mode: realtime
      tf_rate: 50
      initial: [0.0, 0.3, 0.6]
      # Also: command_timeout (0.05 s without a command: brake), max_control_delay (0.002 s:
      # how far the simulation may run ahead of the controllers' answers before it waits).
  # ros_control: joint_state_controller and a PID position controller per joint.
  # controllers: a ROS controller YAML (relative to this file); default: config/demo_control.yaml.
  # The paper's own file, config/arm_model_control.yaml, loads unchanged (its gains let the arm fall).
  - name: controller_manager
    node: controller_manager
  # FK and IK services (fk/compute, ik/solve) and ee_pose from joint_states.
  - name: kinematics
    node: kinematics
