<?xml version="1.0"?>
<!--
  The paper's three-link soft finger (Fakhari, Kao, Keshmiri, ROBOMECH J. 6:15, 2019, Fig. 5, Table 2).
  Units: SI (m, kg, kg m^2, rad). Source of every number: the paper's Table 2.
    l1 = 0.025 m, l2 = 0.2 m, l3 = 0.2 m;  m1 = 0.02 kg, m2 = 0.2 kg, m3 = 0.2 kg (m3 includes the soft tip);
    COM of each link at mid-length (l_Ci = l_i / 2).
    link 1 (vertical rod): Ixx = Iyy = m1 l1^2 / 12, Izz = 0.
    links 2, 3 (thin rods): zero inertia about the rod axis, m l^2 / 12 about the two others.
    Table 2 writes the rod axis as its link x axis; here every rod lies along its link's local z axis,
    so the zero entry is izz. The tensors are the same.
  Joint conventions (Eq. 29 and docs/conventions.md):
    joint1 rotates about world z (q1); joint2 and joint3 pitch about the link's local y axis;
    q2 is measured from the upward vertical, q3 relative to link 2. At q = 0 the finger points straight up.
    Tip centre o_tip: rho = l2 sin q2 + l3 sin(q2+q3), z = l1 + l2 cos q2 + l3 cos(q2+q3), x = rho cos q1, y = rho sin q1.
  The frame "tip" sits at o_tip, the centre of the soft hemisphere of radius R = 0.02 m (visual only: the tip is massless).
-->
<robot name="three_link_soft_finger">
  <material name="finger_blue"><color rgba="0.15 0.35 0.85 1"/></material>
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
    <visual><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.006" length="0.025"/></geometry><material name="finger_blue"/></visual>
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
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry><material name="finger_blue"/></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry></collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="20"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.2"/>
      <inertia ixx="0.0006666666666666669" iyy="0.0006666666666666669" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry><material name="finger_blue"/></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry></collision>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link3"/><child link="tip"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <link name="tip">
    <visual><geometry><sphere radius="0.02"/></geometry><material name="tip_orange"/></visual>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
</robot>
