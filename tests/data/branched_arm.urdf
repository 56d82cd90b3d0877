<?xml version="1.0"?>
<!-- A test arm with every case load_urdf_chain handles: continuous joints about an aligned (z) and
     an unaligned axis, a revolute and a prismatic joint with limits, a fixed joint (flange), a
     side branch (side_joint) and a floating joint on that branch. -->
<robot name="branched_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="waist" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="10" velocity="2.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.01 0.02 0.05" rpy="0.1 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" lower="-1.5" upper="1.5" velocity="1.5"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.3 0 0" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0.6 0.8"/>
    <limit effort="5" velocity="3.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 0 0.01" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="50" lower="0" upper="0.1" velocity="0.5"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link4"/>
    <child link="flange"/>
    <origin xyz="0.05 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="side_joint" type="revolute">
    <parent link="link2"/>
    <child link="side_link"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="5" lower="-1" upper="1" velocity="1"/>
  </joint>
  <link name="side_link">
    <inertial>
      <origin xyz="0 0.05 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="side_free" type="floating">
    <parent link="side_link"/>
    <child link="drone"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
  </joint>
  <link name="drone">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>
