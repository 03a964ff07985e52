<?xml version="1.0"?>
<!--
  The manipulated object (the paper's Table 2): a rectangular box a x b x W lying on the ground z = 0.
  Units: SI (m, kg, kg m^2, rad). Source: Table 2: a = 0.2 m, b = 0.15 m, W = 0.02 m (its height; the tip/object
  contact plane is z = W), m_o = 0.1 kg, I_o = m_o (a^2 + b^2) / 12 about the vertical axis through the COM.
  Planar DOF: three joints in series, x (prismatic along world x), y (prismatic along world y) and theta
  (revolute about world z), so that q_o = [x_o, y_o, theta_o] is an ordinary nq = nv = 3 vector.
  A URDF "planar" joint would give Pinocchio's JointModelPlanar (nq = 4, cos/sin), which is
  awkward to integrate and compare with Eq. 30. The two carrier links are massless.
-->
<robot name="box">
  <material name="box_red"><color rgba="0.85 0.2 0.2 1"/></material>
  <link name="world"/>
  <joint name="x" type="prismatic">
    <parent link="world"/><child link="carrier_x"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="100"/>
  </joint>
  <link name="carrier_x"/>
  <joint name="y" type="prismatic">
    <parent link="carrier_x"/><child link="carrier_y"/><axis xyz="0 1 0"/>
    <limit lower="-10" upper="10" effort="1000" velocity="100"/>
  </joint>
  <link name="carrier_y"/>
  <joint name="theta" type="revolute">
    <!-- revolute, not continuous: Pinocchio stores a continuous joint as (cos, sin), nq = 2 -->
    <parent link="carrier_y"/><child link="box"/><axis xyz="0 0 1"/>
    <limit lower="-1000" upper="1000" effort="1000" velocity="100"/>
  </joint>
  <link name="box">
    <inertial><origin xyz="0 0 0.01"/><mass value="0.1"/>
      <inertia ixx="0.00019083333333333333" iyy="0.00033666666666666675" izz="0.0005208333333333333" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.01"/><geometry><box size="0.2 0.15 0.02"/></geometry><material name="box_red"/></visual>
    <collision><origin xyz="0 0 0.01"/><geometry><box size="0.2 0.15 0.02"/></geometry></collision>
  </link>
</robot>
