<?xml version="1.0"?>
<!-- expect: line 5: <transmission name="t"> has no <joint> -->
<robot name="r">
  <link name="a"/>
  <transmission name="t"><type>transmission_interface/SimpleTransmission</type></transmission>
</robot>
