<?xml version="1.0"?>
<!-- A minimal valid 3-link chain base -> l1 -> l2 -> l3 -> tip. Units: SI (m, kg, kg m^2, rad).
     Every other file of this corpus is this one with a single defect. -->
<robot name="chain">
  <link name="base"/>
  <joint name="joint1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="5"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.1"/>
      <inertia ixx="8.33e-05" iyy="8.33e-05" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.01" length="0.1"/></geometry></visual>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="5"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.1"/>
      <inertia ixx="8.33e-05" iyy="8.33e-05" izz="1e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.02 0.02 0.1"/></geometry></collision>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="5"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.1"/>
      <inertia ixx="8.33e-05" iyy="8.33e-05" izz="1e-06" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.1"/>
  </joint>
  <link name="tip">
    <visual><geometry><sphere radius="0.02"/></geometry></visual>
  </link>
</robot>
