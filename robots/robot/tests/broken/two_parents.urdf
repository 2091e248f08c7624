<?xml version="1.0"?>
<!-- expect: line 10: <joint name="j2">: link `c` is already the child of joint `j1` -->
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <joint name="j1" type="fixed">
    <parent link="a"/><child link="c"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="b"/><child link="c"/>
  </joint>
</robot>
