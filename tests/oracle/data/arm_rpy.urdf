<?xml version="1.0"?>
<!-- TEST FIXTURE for tests/oracle: rpy origins, an unaligned joint axis, a prismatic joint, a
     joint locked by the robot file, a body folded in through a fixed joint, a tool offset.
     Illustrative numbers. -->
<robot name="arm_rpy">
  <link name="world"/>
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 0.02 0.1" rpy="0.1 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.025" iyz="0.002" izz="0.02"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <origin xyz="0.15 0 0.01"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0.001" iyy="0.04" iyz="0" izz="0.035"/>
    </inertial>
  </link>
  <link name="sensor">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <link name="l2b">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="l3">
    <inertial>
      <origin xyz="0.0 0.01 -0.03"/>
      <mass value="1.2"/>
      <inertia ixx="0.006" ixy="0.0005" ixz="0" iyy="0.005" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="flange"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0 0 0.5"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit effort="80" velocity="3" lower="-3" upper="3"/>
    <dynamics damping="1.5"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0.05 0.2" rpy="0 0.25 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit effort="60" velocity="3" lower="-3" upper="3"/>
    <dynamics damping="0.8"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="l2"/>
    <child link="sensor"/>
    <origin xyz="0.1 0.03 0"/>
  </joint>
  <joint name="wrist_lock" type="revolute">
    <parent link="l2"/>
    <child link="l2b"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3" lower="-3" upper="3"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="l2b"/>
    <child link="l3"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="200" velocity="1" lower="-0.1" upper="0.2"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="l3"/>
    <child link="flange"/>
    <origin xyz="0 0 -0.08"/>
  </joint>
</robot>
