<?xml version="1.0"?>
<!-- expect: xacro expansion failed -->
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="a">
    <inertial><mass value="${no_such_property}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
</robot>
