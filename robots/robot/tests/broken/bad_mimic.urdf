<?xml version="1.0"?>
<!-- expect: line 6: <joint name="j">: it mimics `ghost`, which is not a joint of this robot -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
    <mimic joint="ghost" multiplier="1"/>
  </joint>
</robot>
