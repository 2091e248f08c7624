<?xml version="1.0"?>
<!-- expect: line 4: <link name="a">: its principal moments 1.0000, 1.0000, 3.0000 kg·m² break the triangle inequality -->
<robot name="r">
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial>
  </link>
</robot>
