<?xml version="1.0"?>
<!--
  A small box for the small fingers (the Allegro hand's index finger): a softslip object, NOT from
  the paper; same structure as models/box.urdf. It lies on the ground z = 0.
  Units: SI (m, kg, kg m^2, rad). a x b x W = 0.08 x 0.06 x 0.02 m (W is its height; the
  tip/object contact plane is z = W, as Table 2's box), m_o = 0.05 kg, COM at the centre;
  I_xx = m_o (b^2 + W^2) / 12, I_yy = m_o (a^2 + W^2) / 12, I_zz = m_o (a^2 + b^2) / 12.
  Planar DOF: three joints in series, x (prismatic along world x), y (prismatic along world y) and
  theta (revolute about world z, wide limits: a URDF "continuous" joint is (cos, sin) in
  Pinocchio), so that q_o = [x_o, y_o, theta_o] is an ordinary nq = nv = 3 vector. The two
  carrier links are massless.
-->
<robot name="small_box">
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
    <inertial><origin xyz="0 0 0.01"/><mass value="0.05"/>
      <inertia ixx="1.6666666666666667e-05" iyy="2.8333333333333335e-05" izz="4.1666666666666665e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.01"/><geometry><box size="0.08 0.06 0.02"/></geometry><material name="box_red"/></visual>
    <collision><origin xyz="0 0 0.01"/><geometry><box size="0.08 0.06 0.02"/></geometry></collision>
  </link>
</robot>
