<?xml version="1.0"?>
<!-- expect: <link name="a">: this link name is used twice -->
<robot name="r">
  <link name="a"/>
  <link name="a"/>
</robot>
