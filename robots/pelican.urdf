<?xml version="1.0"?>
<!-- Pelican 2-DOF planar arm (Kelly, Santibanez and Loria 2005), the same robot as pelican.toml
     (DH form). World frame: x right, y up, z out of the plane; joint angles from the downward
     vertical, so at q = 0 both links hang along -y. Each link's inertia is a thin plate about its
     centre of mass (Izz = I, Ixx = Iyy = I/2); only Izz acts in the plane. -->
<robot name="pelican">
  <link name="base_link"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 -0.0983 0"/>
      <mass value="6.5225"/>
      <inertia ixx="0.06065" ixy="0" ixz="0" iyy="0.06065" iyz="0" izz="0.1213"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 -0.0229 0"/>
      <mass value="2.0458"/>
      <inertia ixx="0.00808" ixy="0" ixz="0" iyy="0.00808" iyz="0" izz="0.01616"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="q1" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="150" velocity="10" lower="-3.14" upper="3.14"/>
    <dynamics damping="2.288"/>
  </joint>
  <joint name="q2" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 -0.26 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="15" velocity="10" lower="-3.14" upper="3.14"/>
    <dynamics damping="0.175"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tip"/>
    <origin xyz="0 -0.26 0"/>
  </joint>
</robot>
