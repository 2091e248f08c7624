<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- A macro with a default, and a block parameter. -->
  <xacro:macro name="cyl_link" params="name r l mass:=1.0 *origin">
    <link name="${name}">
      <inertial>
        <xacro:insert_block name="origin"/>
        <mass value="${mass}"/>
        <inertia ixx="${mass*(3*r*r + l*l)/12}" ixy="0" ixz="0" iyy="${mass*(3*r*r + l*l)/12}" iyz="0" izz="${mass*r*r/2}"/>
      </inertial>
      <visual><geometry><cylinder radius="${r}" length="${l}"/></geometry></visual>
    </link>
  </xacro:macro>
</robot>
