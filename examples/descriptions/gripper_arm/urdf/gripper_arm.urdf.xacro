<?xml version="1.0"?>
<!-- A 3-DOF arm (yaw, pitch, pitch) with a two-finger gripper. Written for braco's tests and
     docs in the form ROS 2 descriptions take: parameters from YAML (xacro.load_yaml), an
     argument (hand:=false leaves the gripper off), $(find) of its own package, meshes in
     COLLADA (mm units), OBJ and STL (one with a hole), a ros2_control block, a mimic finger,
     a massless tool frame, and an identified inertia that breaks the triangle inequality. -->
<robot name="gripper_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="hand" default="true"/>
  <xacro:property name="p" value="${xacro.load_yaml('$(find gripper_arm_description)/config/arm.yaml')}"/>
  <xacro:property name="m" value="${p['masses']}"/>
  <xacro:property name="pkg" value="package://gripper_arm_description"/>

  <material name="steel"><color rgba="0.55 0.57 0.6 1"/></material>

  <!-- A solid box's inertia about its centre: I_xx = m (b² + c²) / 12 (and so on). -->
  <xacro:macro name="box_inertial" params="mass x y z oz">
    <inertial>
      <origin xyz="0 0 ${oz}"/>
      <mass value="${mass}"/>
      <inertia ixx="${mass * (y*y + z*z) / 12}" ixy="0" ixz="0" iyy="${mass * (x*x + z*z) / 12}" iyz="0" izz="${mass * (x*x + y*y) / 12}"/>
    </inertial>
  </xacro:macro>

  <link name="base_link">
    <visual><geometry><mesh filename="${pkg}/meshes/base.dae"/></geometry></visual>
    <collision><origin xyz="0 0 ${p['base_height'] / 2}"/><geometry><box size="0.2 0.2 ${p['base_height']}"/></geometry></collision>
    <xacro:box_inertial mass="${m['base']}" x="0.2" y="0.2" z="${p['base_height']}" oz="${p['base_height'] / 2}"/>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="turret"/>
    <origin xyz="0 0 ${p['base_height']}"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-pi}" upper="${pi}" effort="40" velocity="2"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="turret">
    <visual><origin xyz="0 0 ${p['shoulder_height'] / 2}"/><geometry><cylinder radius="0.05" length="${p['shoulder_height']}"/></geometry><material name="steel"/></visual>
    <xacro:box_inertial mass="${m['turret']}" x="0.1" y="0.1" z="${p['shoulder_height']}" oz="${p['shoulder_height'] / 2}"/>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="turret"/><child link="upper_arm"/>
    <origin xyz="0 0 ${p['shoulder_height']}"/>
    <axis xyz="0 1 0"/>
    <limit lower="${-pi / 2}" upper="${pi / 2}" effort="60" velocity="2"/>
    <dynamics damping="0.5"/>
  </joint>
  <link name="upper_arm">
    <visual><geometry><mesh filename="${pkg}/meshes/upper_arm.obj"/></geometry></visual>
    <collision><geometry><mesh filename="${pkg}/meshes/upper_arm.obj"/></geometry></collision>
    <!-- Identified on the real arm: izz exceeds ixx + iyy by 8 % (no rigid body has that). -->
    <inertial>
      <origin xyz="0 0 ${p['upper_arm'] / 2}"/>
      <mass value="${m['upper_arm']}"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.0108"/>
    </inertial>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 0 ${p['upper_arm']}"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
    <dynamics damping="0.3"/>
  </joint>
  <link name="forearm">
    <visual><geometry><mesh filename="${pkg}/meshes/forearm.stl" scale="0.001 0.001 0.001"/></geometry><material name="steel"/></visual>
    <xacro:box_inertial mass="${m['forearm']}" x="0.05" y="0.05" z="${p['forearm']}" oz="${p['forearm'] / 2}"/>
  </link>

  <joint name="flange" type="fixed">
    <parent link="forearm"/><child link="hand"/>
    <origin xyz="0 0 ${p['forearm']}"/>
  </joint>
  <link name="hand">
    <visual><origin xyz="0 0 0.02"/><geometry><box size="0.04 0.1 0.04"/></geometry><material name="steel"/></visual>
    <xacro:box_inertial mass="${m['hand']}" x="0.04" y="0.1" z="0.04" oz="0.02"/>
  </link>

  <!-- The tool centre point: a massless frame, as published descriptions write it. -->
  <joint name="tool_joint" type="fixed">
    <parent link="hand"/><child link="tool0"/>
    <origin xyz="0 0 ${p['tool_offset']}"/>
  </joint>
  <link name="tool0">
    <inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>

  <xacro:if value="$(arg hand)">
    <xacro:macro name="finger" params="side sign">
      <joint name="finger_${side}_joint" type="prismatic">
        <parent link="hand"/><child link="finger_${side}"/>
        <origin xyz="0 ${sign * 0.01} 0.04"/>
        <axis xyz="0 ${sign} 0"/>
        <limit lower="0" upper="${p['finger_travel']}" effort="20" velocity="0.1"/>
        <xacro:if value="${side == 'right'}">
          <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
        </xacro:if>
      </joint>
      <link name="finger_${side}">
        <visual><origin xyz="0 0 0.025"/><geometry><box size="0.02 0.01 0.05"/></geometry><material name="steel"/></visual>
        <xacro:box_inertial mass="${m['finger']}" x="0.02" y="0.01" z="0.05" oz="0.025"/>
      </link>
    </xacro:macro>
    <xacro:finger side="left" sign="1"/>
    <xacro:finger side="right" sign="-1"/>
  </xacro:if>

  <ros2_control name="GripperArmSystem" type="system">
    <hardware><plugin>gazebo_ros2_control/GazeboSystem</plugin></hardware>
    <joint name="joint1"><command_interface name="position"/><state_interface name="position"><param name="initial_value">0.0</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="joint2"><command_interface name="position"/><state_interface name="position"><param name="initial_value">0.3</param></state_interface><state_interface name="velocity"/></joint>
    <joint name="joint3"><command_interface name="position"/><state_interface name="position"><param name="initial_value">0.6</param></state_interface><state_interface name="velocity"/></joint>
    <xacro:if value="$(arg hand)">
      <joint name="finger_left_joint"><command_interface name="position"/><state_interface name="position"/><state_interface name="velocity"/></joint>
    </xacro:if>
  </ros2_control>

  <gazebo>
    <plugin filename="libgazebo_ros2_control.so" name="gazebo_ros2_control">
      <parameters>$(find gripper_arm_description)/config/controllers.yaml</parameters>
    </plugin>
  </gazebo>
</robot>
