<?xml version="1.0"?>
<!-- expect: line 4: <link name="a">: mesh `open_triangle.stl` is not closed: 3 edge(s) -->
<robot name="r">
  <link name="a">
    <collision><geometry><mesh filename="open_triangle.stl"/></geometry></collision>
  </link>
</robot>
