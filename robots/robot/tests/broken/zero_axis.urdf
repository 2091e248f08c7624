<?xml version="1.0"?>
<!-- expect: line 6: <joint name="j">: its axis is zero -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="continuous">
    <parent link="a"/><child link="b"/><axis xyz="0 0 0"/>
  </joint>
</robot>
