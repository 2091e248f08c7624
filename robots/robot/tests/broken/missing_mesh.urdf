<?xml version="1.0"?>
<!-- expect: line 4: <link name="a">: mesh `meshes/nowhere.stl` not found at -->
<robot name="r">
  <link name="a">
    <visual><geometry><mesh filename="meshes/nowhere.stl"/></geometry></visual>
  </link>
</robot>
