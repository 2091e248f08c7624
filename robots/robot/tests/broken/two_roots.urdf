<?xml version="1.0"?>
<!-- expect: 2 links have no parent (a, b) -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
</robot>
