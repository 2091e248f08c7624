<?xml version="1.0"?>
<!-- Every xacro feature braco relies on: include, properties, math, macros with defaults
     and blocks, if/unless, args. features.urdf is what PyPI xacro 2.1.1 writes for it. -->
<robot name="features" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="with_tool" default="true"/>
  <xacro:include filename="parts.xacro"/>
  <xacro:property name="arm_len" value="0.5"/>
  <xacro:property name="half" value="${arm_len/2}"/>
  <link name="base"/>
  <xacro:cyl_link name="arm" r="0.05" l="${arm_len}" mass="2.5">
    <origin xyz="0 0 ${half}" rpy="0 0 0"/>
  </xacro:cyl_link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-pi/2}" upper="${pi/2}" effort="${10*2}" velocity="1"/>
  </joint>
  <xacro:if value="$(arg with_tool)">
    <xacro:cyl_link name="tool" r="0.02" l="0.1">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
    </xacro:cyl_link>
    <joint name="j2" type="prismatic">
      <parent link="arm"/><child link="tool"/>
      <origin xyz="0 0 ${arm_len}"/>
      <axis xyz="0 0 1"/>
      <limit lower="0" upper="0.1" effort="5" velocity="0.1"/>
    </joint>
    <link name="finger"/>
    <joint name="j3" type="prismatic">
      <parent link="arm"/><child link="finger"/>
      <origin xyz="0 0 ${arm_len}"/>
      <axis xyz="1 0 0"/>
      <limit lower="-0.1" upper="0.1" effort="5" velocity="0.1"/>
      <mimic joint="j2" multiplier="-1" offset="0.01"/>
    </joint>
  </xacro:if>
  <xacro:unless value="$(arg with_tool)">
    <link name="no_tool"/>
    <joint name="j_no_tool" type="fixed"><parent link="arm"/><child link="no_tool"/></joint>
  </xacro:unless>
</robot>
