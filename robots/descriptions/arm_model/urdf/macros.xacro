<?xml version="1.0"?>
<!-- The macros of the paper's Figure 2: a box link, a joint (with its transmission, as
     gazebo_ros_control needs), and a mesh link. Units: m, kg, kg·m², rad, N·m, rad/s. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:macro name="m_link_box" params="name origin_xyz origin_rpy size mass ixx ixy ixz iyy iyz izz">
    <link name="${name}">
      <inertial>
        <mass value="${mass}"/>
        <origin rpy="${origin_rpy}" xyz="${origin_xyz}"/>
        <inertia ixx="${ixx}" ixy="${ixy}" ixz="${ixz}" iyy="${iyy}" iyz="${iyz}" izz="${izz}"/>
      </inertial>
      <collision>
        <origin rpy="${origin_rpy}" xyz="${origin_xyz}"/>
        <geometry><box size="${size}"/></geometry>
      </collision>
      <visual>
        <origin rpy="${origin_rpy}" xyz="${origin_xyz}"/>
        <geometry><box size="${size}"/></geometry>
        <material name="grey"><color rgba="0.5 0.5 0.55 1"/></material>
      </visual>
    </link>
  </xacro:macro>

  <xacro:macro name="m_joint" params="name type axis_xyz origin_rpy origin_xyz parent child limit_e limit_l limit_u limit_v">
    <joint name="${name}" type="${type}">
      <axis xyz="${axis_xyz}"/>
      <limit effort="${limit_e}" lower="${limit_l}" upper="${limit_u}" velocity="${limit_v}"/>
      <origin rpy="${origin_rpy}" xyz="${origin_xyz}"/>
      <parent link="${parent}"/>
      <child link="${child}"/>
    </joint>
    <transmission name="trans_${name}">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="${name}">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      </joint>
      <actuator name="motor_${name}">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
        <mechanicalReduction>1</mechanicalReduction>
      </actuator>
    </transmission>
  </xacro:macro>

  <xacro:macro name="m_link_mesh" params="name origin_xyz origin_rpy meshfile meshscale mass ixx ixy ixz iyy iyz izz color:='0.9 0.45 0.1 1'">
    <link name="${name}">
      <inertial>
        <mass value="${mass}"/>
        <origin rpy="${origin_rpy}" xyz="${origin_xyz}"/>
        <inertia ixx="${ixx}" ixy="${ixy}" ixz="${ixz}" iyy="${iyy}" iyz="${iyz}" izz="${izz}"/>
      </inertial>
      <collision>
        <origin rpy="0 0 0" xyz="0 0 0"/>
        <geometry><mesh filename="${meshfile}" scale="${meshscale}"/></geometry>
      </collision>
      <visual>
        <origin rpy="0 0 0" xyz="0 0 0"/>
        <geometry><mesh filename="${meshfile}" scale="${meshscale}"/></geometry>
        <material name="${name}_color"><color rgba="${color}"/></material>
      </visual>
    </link>
  </xacro:macro>

</robot>
