<?xml version="1.0"?>
<!-- UR5, written by robots/tools/write_dh_robots.py from published data.
     Kinematics: Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5):
       d = 0.089159, 0, 0, 0.10915, 0.09465, 0.0823 m; a = 0, -0.425, -0.39225, 0, 0, 0 m;
       alpha = pi/2, 0, 0, pi/2, -pi/2, 0 rad (standard DH).
     The frame of link i is DH frame i-1 turned by q_i, so joint i+1 sits at
     xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0) and every joint turns about its own z.
     Masses and centres of mass: same source. Inertias: solid cylinders (UR gives none),
     as in ur_description. Limits: UR5 manual (+-2 pi), efforts and velocities from ur_description. -->
<robot name="ur5">
  <link name="base_link">
    <visual><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.075" length="0.06"/></geometry><material name="ur_grey"><color rgba="0.7 0.7 0.7 1"/></material></visual>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.063549" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
    <visual><origin xyz="0 -0.00193 0.063549"/><geometry><sphere radius="0.06"/></geometry><material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><origin xyz="0 -0.00193 0.063549"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.2268907667" iyz="0" izz="0.2268907667"/>
    </inertial>
    <visual><origin xyz="-0.2125 0 0.11336"/><geometry><sphere radius="0.06"/></geometry><material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><origin xyz="-0.2125 0 0.11336"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.004095" ixy="0" ixz="0" iyy="0.04944333333" iyz="0" izz="0.04944333333"/>
    </inertial>
    <visual><origin xyz="-0.24225 0 0.0265"/><geometry><sphere radius="0.06"/></geometry><material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><origin xyz="-0.24225 0 0.0265"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.10735" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
    <visual><origin xyz="0 -0.01634 0.10735"/><geometry><sphere radius="0.06"/></geometry><material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><origin xyz="0 -0.01634 0.10735"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.09285" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0" ixz="0" iyy="0.0025599" iyz="0" izz="0.0021942"/>
    </inertial>
    <visual><origin xyz="0 0.01634 0.09285"/><geometry><sphere radius="0.06"/></geometry><material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><origin xyz="0 0.01634 0.09285"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.15"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0" ixz="0" iyy="8.4695925e-05" iyz="0" izz="0.0001321171875"/>
    </inertial>
    <visual><origin xyz="0 0 0.081141"/><geometry><sphere radius="0.0375"/></geometry><material name="ur_blue"><color rgba="0.3 0.5 0.8 1"/></material></visual>
    <collision><origin xyz="0 0 0.081141"/><geometry><sphere radius="0.0375"/></geometry></collision>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
  <transmission name="shoulder_pan_joint_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_pan_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_pan_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="shoulder_lift_joint_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_lift_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_lift_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="elbow_joint_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="elbow_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="elbow_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="wrist_1_joint_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_1_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="wrist_1_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="wrist_2_joint_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_2_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="wrist_2_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="wrist_3_joint_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_3_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="wrist_3_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <gazebo><plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so"><robotNamespace>/ur5</robotNamespace></plugin></gazebo>
</robot>
