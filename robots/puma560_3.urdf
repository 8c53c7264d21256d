<?xml version="1.0"?>
<!-- Puma 560, first three links (Corke's standard-DH model, Robotics Toolbox mdl_puma560), the
     same robot as puma560_3.toml (DH form). Every link frame is parallel to the world frame at
     q = 0 (no rpy): joint 2 and 3 turn about -y. Centres of mass and inertia tensors are the DH
     file's, moved into these frames (DH frame 1 = L1 Rx(90 deg), frame 2 = L2 Tx(a2) Rx(90 deg),
     frame 3 = L3 T(a3, -d3, 0)). Link 1's mass (0 in the source: it does not act) is 1 kg on the
     joint axis, where it changes neither H nor g; its inertia Ixx = Izz = 0.35/2 (the source gives
     only the acting moment 0.35) satisfies the triangle inequality. Link 3's Izz is 0.02, not the
     source's 0.0125, which violates the triangle inequality (see puma560_3.toml). -->
<robot name="puma560_3">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.175" ixy="0" ixz="0" iyy="0.175" iyz="0" izz="0.35"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 -0.2275 0.006"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.539" iyz="0" izz="0.524"/>
    </inertial>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 -0.16415 0.07"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="wrist"/>
  <joint name="q1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit effort="97.6" velocity="5" lower="-2.79" upper="2.79"/>
    <dynamics damping="5.8"/>
  </joint>
  <joint name="q2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 -1 0"/>
    <limit effort="186.4" velocity="5" lower="-3.93" upper="0.79"/>
    <dynamics damping="9.5"/>
  </joint>
  <joint name="q3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="89.4" velocity="5" lower="-0.79" upper="3.93"/>
    <dynamics damping="3.98"/>
  </joint>
  <joint name="wrist_joint" type="fixed">
    <parent link="link3"/>
    <child link="wrist"/>
    <origin xyz="0.0203 -0.15005 0"/>
  </joint>
</robot>
