<?xml version="1.0"?>
<!-- Not a URDF model: the joint's child link is missing. -->
<robot name="malformed">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="nowhere"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" lower="-1" upper="1" velocity="1"/>
  </joint>
</robot>
