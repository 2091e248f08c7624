<!-- expect: not a valid URDF -->
<robot name="r"><link name="a"></robot>
