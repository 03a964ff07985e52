<?xml version="1.0"?>
<!--
  A four-link soft finger: a softslip variant of the paper's three-link finger (Fakhari, Kao,
  Keshmiri, ROBOMECH J. 6:15, 2019, Fig. 5, Table 2) with one more pitch joint. NOT from the paper:
  the lengths and masses of links 3 and 4 are softslip's choice (the paper's link 3 split in two).
  Units: SI (m, kg, kg m^2, rad).
    l1 = 0.025 m, l2 = 0.2 m, l3 = 0.1 m, l4 = 0.1 m (same total reach as the paper's finger);
    m1 = 0.02 kg, m2 = 0.2 kg, m3 = 0.1 kg, m4 = 0.1 kg (m4 includes the soft tip);
    COM of each link at mid-length; every link a thin rod along its local z axis:
    zero inertia about the rod axis (izz), m l^2 / 12 about the two others (as Table 2).
  Joint conventions (as models/three_link_soft_finger.urdf and docs/conventions.md):
    joint1 rotates about world z; joint2, joint3 and joint4 pitch about the link's local y axis;
    q2 is measured from the upward vertical, q3 and q4 relative to the previous link.
    At q = 0 the finger points straight up.
    Tip centre o_tip: rho = l2 sin q2 + l3 sin(q2+q3) + l4 sin(q2+q3+q4),
    z = l1 + l2 cos q2 + l3 cos(q2+q3) + l4 cos(q2+q3+q4), x = rho cos q1, y = rho sin q1.
  Four joints for a three-dimensional tip task (x, y, and z for the normal force): the finger is
  redundant; softslip's controller uses a damped pseudo-inverse of J_t with a null-space posture
  term (controller.K_post) that holds the remaining self-motion near the start configuration.
  The frame "tip" sits at o_tip, the centre of the soft hemisphere of radius R = 0.02 m
  (visual only: the tip is massless).
-->
<robot name="four_link_finger">
  <material name="finger_olive"><color rgba="0.45 0.50 0.15 1"/></material>
  <material name="tip_orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="base_grey"><color rgba="0.4 0.4 0.4 1"/></material>

  <link name="base_link">
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.015" length="0.01"/></geometry><material name="base_grey"/></visual>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="20"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/>
      <inertia ixx="1.0416666666666667e-06" iyy="1.0416666666666667e-06" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.006" length="0.025"/></geometry><material name="finger_olive"/></visual>
    <collision><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.006" length="0.025"/></geometry></collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="20"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.2"/>
      <inertia ixx="0.0006666666666666669" iyy="0.0006666666666666669" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry><material name="finger_olive"/></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry></collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="20"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.1"/>
      <inertia ixx="8.333333333333336e-05" iyy="8.333333333333336e-05" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.006" length="0.1"/></geometry><material name="finger_olive"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.006" length="0.1"/></geometry></collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="20"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.1"/>
      <inertia ixx="8.333333333333336e-05" iyy="8.333333333333336e-05" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.006" length="0.1"/></geometry><material name="finger_olive"/></visual>
    <collision><origin xyz="0 0 0.05"/><geometry><cylinder radius="0.006" length="0.1"/></geometry></collision>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link4"/><child link="tip"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="tip">
    <visual><geometry><sphere radius="0.02"/></geometry><material name="tip_orange"/></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
</robot>
