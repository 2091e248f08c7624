# Link lengths (m) and masses (kg) of the gripper arm, read by the xacro with xacro.load_yaml.
base_height: 0.1       # the plinth (meshes/base.dae)
shoulder_height: 0.3   # base top to the shoulder axis
upper_arm: 0.25        # shoulder to elbow
forearm: 0.2           # elbow to the wrist flange
tool_offset: 0.08      # flange to the tool centre point (tool0)
masses: {base: 4.0, turret: 1.2, upper_arm: 0.9, forearm: 0.6, hand: 0.3, finger: 0.05}
finger_travel: 0.03    # each finger's stroke (m)
