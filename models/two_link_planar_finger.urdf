<?xml version="1.0"?>
<!--
  A two-link planar soft finger: a softslip variant of the paper's three-link finger (Fakhari, Kao,
  Keshmiri, ROBOMECH J. 6:15, 2019, Fig. 5, Table 2) with the base yaw joint removed (the post is
  fixed). NOT from the paper. Units: SI (m, kg, kg m^2, rad).
    l1 = 0.025 m (fixed vertical post), l2 = 0.2 m, l3 = 0.2 m;
    m1 = 0.02 kg (post, fixed to the base: it never moves), m2 = 0.2 kg, m3 = 0.2 kg
    (m3 includes the soft tip); COM of each link at mid-length; every link a thin rod along its
    local z axis: zero inertia about the rod axis (izz), m l^2 / 12 about the two others (Table 2).
  Joints: joint2 and joint3 pitch about the link's local y axis (the paper's q2, q3): q2 from the
  upward vertical toward +x, q3 relative to link 2. The finger moves in the world x-z plane:
    tip centre o_tip: x = l2 sin q2 + l3 sin(q2+q3), y = 0, z = l1 + l2 cos q2 + l3 cos(q2+q3).
  What it can and cannot do: with two joints it controls the tip's x (pushing) and z (the normal
  force, through d) but NOT y, and it cannot turn about z. Its tip task is pushing the box along
  the x axis on the line y = 0 while regulating the normal force; softslip's controller then
  inverts the 3x2 J_t with a least-squares pseudo-inverse, damped near singularities (the y row
  is identically zero, so the y component of the task acceleration is ignored). A lateral force
  or moment on the tip is carried by the joints' bearings, not resisted by the actuators: the
  box cannot be steered sideways, and any y or theta error it picks up is not corrected.
  The frame "tip" sits at o_tip, the centre of the soft hemisphere of radius R = 0.02 m
  (visual only: the tip is massless).
-->
<robot name="two_link_planar_finger">
  <material name="finger_slate"><color rgba="0.25 0.30 0.40 1"/></material>
  <material name="tip_orange"><color rgba="0.95 0.55 0.1 1"/></material>
  <material name="base_grey"><color rgba="0.4 0.4 0.4 1"/></material>

  <link name="base_link">
    <visual><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.015" length="0.01"/></geometry><material name="base_grey"/></visual>
  </link>

  <joint name="post_joint" type="fixed">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 0.0125"/><mass value="0.02"/>
      <inertia ixx="1.0416666666666667e-06" iyy="1.0416666666666667e-06" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.0125"/><geometry><cylinder radius="0.006" length="0.025"/></geometry><material name="finger_slate"/></visual>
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
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry><material name="finger_slate"/></visual>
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
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.006" length="0.2"/></geometry><material name="finger_slate"/></visual>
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
