<?xml version="1.0"?>
<!-- arm_model: the paper's 3-DOF arm (a yaw joint, then two pitch joints).
     Base: a 1 m cube of 1024 kg, I = m(a²+a²)/12 = 170.667 kg·m² (the paper's Figure 2).
     Links 00..02: solid cylinders of the same density, 1024 kg/m³, meshed in millimetres
     (scale 0.001, as CAD exports them); link_00 is the paper's 157.633 kg mesh link
     (r = 0.35 m, h = 0.4 m: 1024·π·0.35²·0.4 = 157.633 kg).
     Cylinder inertia about its centre (axis z): izz = m r²/2, ixx = iyy = m(3r² + h²)/12.
     The meshes are written by `cargo test -p braco-robot` (robots/robot/tests/builtin_robots.rs). -->
<robot name="arm_model" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find arm_model)/urdf/macros.xacro"/>

  <xacro:property name="density" value="1024"/>
  <xacro:property name="r1" value="0.1"/>
  <xacro:property name="h1" value="1.0"/>
  <xacro:property name="m1" value="${density*pi*r1*r1*h1}"/>
  <xacro:property name="r2" value="0.08"/>
  <xacro:property name="h2" value="0.8"/>
  <xacro:property name="m2" value="${density*pi*r2*r2*h2}"/>

  <!-- The world, and the base fixed to it with its bottom face on the ground. -->
  <link name="world"/>
  <joint name="world_to_base" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin rpy="0 0 0" xyz="0 0 0.5"/>
  </joint>

  <xacro:m_link_box name="base_link" origin_rpy="0 0 0" origin_xyz="0 0 0" size="1 1 1"
      mass="1024" ixx="170.667" ixy="0" ixz="0" iyy="170.667" iyz="0" izz="170.667"/>

  <xacro:m_joint name="base_to_00" type="revolute" axis_xyz="0 0 1" origin_rpy="0 0 0" origin_xyz="0 0 0.5"
      parent="base_link" child="link_00" limit_e="1000" limit_l="-3.14" limit_u="3.14" limit_v="0.5"/>

  <xacro:m_link_mesh name="link_00" origin_rpy="0 0 0" origin_xyz="0 0 0.2"
      meshfile="package://arm_model/meshes/link_00.stl" meshscale="0.001 0.001 0.001"
      mass="157.633" ixx="6.9293" ixy="0" ixz="0" iyy="6.9293" iyz="0" izz="9.6550"/>

  <xacro:m_joint name="00_to_01" type="revolute" axis_xyz="0 1 0" origin_rpy="0 0 0" origin_xyz="0 0 0.4"
      parent="link_00" child="link_01" limit_e="1000" limit_l="-1.57" limit_u="1.57" limit_v="0.5"/>

  <xacro:m_link_mesh name="link_01" origin_rpy="0 0 0" origin_xyz="0 0 ${h1/2}"
      meshfile="package://arm_model/meshes/link_01.stl" meshscale="0.001 0.001 0.001"
      mass="${m1}" ixx="${m1*(3*r1*r1 + h1*h1)/12}" ixy="0" ixz="0" iyy="${m1*(3*r1*r1 + h1*h1)/12}" iyz="0" izz="${m1*r1*r1/2}"
      color="0.2 0.4 0.8 1"/>

  <xacro:m_joint name="01_to_02" type="revolute" axis_xyz="0 1 0" origin_rpy="0 0 0" origin_xyz="0 0 ${h1}"
      parent="link_01" child="link_02" limit_e="1000" limit_l="-2.6" limit_u="2.6" limit_v="0.5"/>

  <xacro:m_link_mesh name="link_02" origin_rpy="0 0 0" origin_xyz="0 0 ${h2/2}"
      meshfile="package://arm_model/meshes/link_02.stl" meshscale="0.001 0.001 0.001"
      mass="${m2}" ixx="${m2*(3*r2*r2 + h2*h2)/12}" ixy="0" ixz="0" iyy="${m2*(3*r2*r2 + h2*h2)/12}" iyz="0" izz="${m2*r2*r2/2}"
      color="0.9 0.8 0.1 1"/>

  <!-- The end effector: a frame at the tip of link_02. -->
  <link name="ee_link"/>
  <joint name="02_to_ee" type="fixed">
    <parent link="link_02"/>
    <child link="ee_link"/>
    <origin rpy="0 0 0" xyz="0 0 ${h2}"/>
  </joint>

  <gazebo>
    <plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so">
      <robotNamespace>/arm_model</robotNamespace>
    </plugin>
  </gazebo>
</robot>
