<?xml version="1.0"?>
<!-- expect: line 4: <link name="a">: its mass is -1 kg -->
<robot name="r">
  <link name="a">
    <inertial><mass value="-1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
</robot>
