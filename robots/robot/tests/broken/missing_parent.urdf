<?xml version="1.0"?>
<!-- expect: line 6: <joint name="j">: its parent link `nope` does not exist -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="fixed">
    <parent link="nope"/><child link="b"/>
  </joint>
</robot>
