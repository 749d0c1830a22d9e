<?xml version="1.0"?>
<!-- Body 'v' exported by bodymap.urdf: 5 segments, 4 DOFs, 5 kg. Generated file; do not edit. -->
<robot name="v">
  <material name="bodymap_segment"><color rgba="0.72 0.74 0.78 1"/></material>
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="3.6e-07" ixy="0" ixz="0" iyy="3.6e-07" iyz="0" izz="3.6e-07"/>
    </inertial>
  </link>
  <joint name="waist_to_LAm" type="fixed">
    <parent link="waist"/>
    <child link="LAm"/>
    <origin xyz="0 0 0" rpy="0 0.698131701 1.57079633"/>
  </joint>
  <link name="LAm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="3.6e-07" ixy="0" ixz="0" iyy="3.6e-07" iyz="0" izz="3.6e-07"/>
    </inertial>
  </link>
  <joint name="LA_theta" type="revolute">
    <parent link="LAm"/>
    <child link="LA_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705973" upper="2.96705973" effort="40.4419703" velocity="4.22331193"/>
  </joint>
  <link name="LA_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="3.6e-07" ixy="0" ixz="0" iyy="3.6e-07" iyz="0" izz="3.6e-07"/>
    </inertial>
  </link>
  <joint name="LA_phi" type="revolute">
    <parent link="LA_theta_link"/>
    <child link="LA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.872664626" upper="2.26892803" effort="40.4257838" velocity="4.22331193"/>
  </joint>
  <link name="LA">
    <inertial>
      <origin xyz="0.275 0 0" rpy="0 0 0"/>
      <mass value="2.4975"/>
      <inertia ixx="0.001123875" ixy="0" ixz="0" iyy="0.06351975" iyz="0" izz="0.06351975"/>
    </inertial>
    <visual><origin xyz="0.275 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.55"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.55 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.275 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.55"/></geometry></collision>
  </link>
  <joint name="waist_to_RAm" type="fixed">
    <parent link="waist"/>
    <child link="RAm"/>
    <origin xyz="0 0 0" rpy="0 0.698131701 -1.57079633"/>
  </joint>
  <link name="RAm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="3.6e-07" ixy="0" ixz="0" iyy="3.6e-07" iyz="0" izz="3.6e-07"/>
    </inertial>
  </link>
  <joint name="RA_theta" type="revolute">
    <parent link="RAm"/>
    <child link="RA_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705973" upper="2.96705973" effort="40.4419703" velocity="4.22331193"/>
  </joint>
  <link name="RA_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="3.6e-07" ixy="0" ixz="0" iyy="3.6e-07" iyz="0" izz="3.6e-07"/>
    </inertial>
  </link>
  <joint name="RA_phi" type="revolute">
    <parent link="RA_theta_link"/>
    <child link="RA"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.872664626" upper="2.26892803" effort="40.4257838" velocity="4.22331193"/>
  </joint>
  <link name="RA">
    <inertial>
      <origin xyz="0.275 0 0" rpy="0 0 0"/>
      <mass value="2.4975"/>
      <inertia ixx="0.001123875" ixy="0" ixz="0" iyy="0.06351975" iyz="0" izz="0.06351975"/>
    </inertial>
    <visual><origin xyz="0.275 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.55"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.55 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.275 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.55"/></geometry></collision>
  </link>
</robot>
