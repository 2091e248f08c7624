<?xml version="1.0"?>
<!-- Franka Emika Panda (arm only, no hand), written by robots/tools/write_dh_robots.py.
     Joint origins: franka_description panda_arm.xacro (= Franka modified DH: d1 = 0.333, d3 = 0.316,
     a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088, flange d = 0.107 m).
     Limits: Franka documentation, "Limits for Panda".
     Inertials: Gaz et al., IEEE RA-L 4(4) 2019 (identified, physically feasible).
     Visuals: spheres at each centre of mass (no meshes shipped). -->
<robot name="panda">
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
    <visual><origin xyz="-0.041018 -0.00014 0.049974"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="-0.041018 -0.00014 0.049974"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/><child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
    <visual><origin xyz="0.003875 0.002081 -0.04762"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="0.003875 0.002081 -0.04762"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/><child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
    <visual><origin xyz="-0.003141 -0.02872 0.003495"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="-0.003141 -0.02872 0.003495"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
    <visual><origin xyz="0.027518 0.039252 -0.066502"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="0.027518 0.039252 -0.066502"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
    <visual><origin xyz="-0.05317 0.104419 0.027454"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="-0.05317 0.104419 0.027454"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/><child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
    <visual><origin xyz="-0.011953 0.041065 -0.038437"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="-0.011953 0.041065 -0.038437"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/><child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
    <visual><origin xyz="0.060149 -0.014117 -0.010517"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="0.060149 -0.014117 -0.010517"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/><child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <link name="panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
    <visual><origin xyz="0.010517 -0.004252 0.061597"/><geometry><sphere radius="0.06"/></geometry><material name="panda_white"><color rgba="0.95 0.95 0.95 1"/></material></visual>
    <collision><origin xyz="0.010517 -0.004252 0.061597"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="panda_link8"/>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/><child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <ros2_control name="panda_start" type="system">
    <joint name="panda_joint1"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">0</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="panda_joint2"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">-0.7853981634</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="panda_joint3"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">0</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="panda_joint4"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">-2.35619449</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="panda_joint5"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">0</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="panda_joint6"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">1.570796327</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="panda_joint7"><command_interface name="effort"/><state_interface name="position"><param name="initial_value">0.7853981634</param></state_interface><state_interface name="velocity"/></joint>
  </ros2_control>
  <transmission name="panda_joint1_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint1_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="panda_joint2_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint2"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint2_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="panda_joint3_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint3"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint3_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="panda_joint4_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint4"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint4_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="panda_joint5_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint5"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint5_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="panda_joint6_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint6"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint6_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <transmission name="panda_joint7_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint7"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="panda_joint7_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <gazebo><plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so"><robotNamespace>/panda</robotNamespace></plugin></gazebo>
</robot>
