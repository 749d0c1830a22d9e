<?xml version="1.0"?>
<!-- Body 'dual-arm' exported by bodymap.urdf: 12 segments, 12 DOFs, 15 kg. Generated file; do not edit. -->
<robot name="dual-arm">
  <material name="bodymap_segment"><color rgba="0.72 0.74 0.78 1"/></material>
  <link name="rack">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="4.5e-07" ixy="0" ixz="0" iyy="4.5e-07" iyz="0" izz="4.5e-07"/>
    </inertial>
  </link>
  <joint name="rack_to_RKm" type="fixed">
    <parent link="rack"/>
    <child link="RKm"/>
    <origin xyz="0 0 0" rpy="0 -1.57079633 0"/>
  </joint>
  <link name="RKm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="4.5e-07" ixy="0" ixz="0" iyy="4.5e-07" iyz="0" izz="4.5e-07"/>
    </inertial>
  </link>
  <joint name="RKm_to_LCl" type="fixed">
    <parent link="RKm"/>
    <child link="LCl"/>
    <origin xyz="0 0 0" rpy="1.57079633 0 1.57079633"/>
  </joint>
  <link name="LCl">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="2.63280029"/>
      <inertia ixx="0.00329100036" ixy="0" ixz="0" iyy="0.0153580017" iyz="0" izz="0.0153580017"/>
    </inertial>
    <visual><origin xyz="0.125 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.25"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.25 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.125 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.25"/></geometry></collision>
  </link>
  <joint name="LCl_to_LSm" type="fixed">
    <parent link="LCl"/>
    <child link="LSm"/>
    <origin xyz="0.25 0 0" rpy="0 1.57079633 0"/>
  </joint>
  <link name="LSm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="4.5e-07" ixy="0" ixz="0" iyy="4.5e-07" iyz="0" izz="4.5e-07"/>
    </inertial>
  </link>
  <joint name="LS_theta" type="revolute">
    <parent link="LSm"/>
    <child link="LS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="1.04719755" effort="107.376084" velocity="3.61662826"/>
  </joint>
  <link name="LS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="1.0125e-06" ixy="0" ixz="0" iyy="1.0125e-06" iyz="0" izz="1.0125e-06"/>
    </inertial>
  </link>
  <joint name="LS_phi" type="revolute">
    <parent link="LS_theta_link"/>
    <child link="LS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="107.348494" velocity="3.61662826"/>
  </joint>
  <link name="LS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.55908188"/>
      <inertia ixx="0.00259107041" ixy="0" ixz="0" iyy="0.0204886493" iyz="0" izz="0.0204886493"/>
    </inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.045" length="0.3"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.3 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.15 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.045" length="0.3"/></geometry></collision>
  </link>
  <joint name="LE_theta" type="revolute">
    <parent link="LS"/>
    <child link="LE_theta_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.61799388" upper="0" effort="30.5178953" velocity="4.66904701"/>
  </joint>
  <link name="LE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="7.22e-07" ixy="0" ixz="0" iyy="7.22e-07" iyz="0" izz="7.22e-07"/>
    </inertial>
  </link>
  <joint name="LE_phi" type="revolute">
    <parent link="LE_theta_link"/>
    <child link="LE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="30.5013409" velocity="4.66904701"/>
  </joint>
  <link name="LE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.58153367"/>
      <inertia ixx="0.00114186731" ixy="0" ixz="0" iyy="0.00948023997" iyz="0" izz="0.00948023997"/>
    </inertial>
    <visual><origin xyz="0.13 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.038" length="0.26"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.038"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.26 0 0" rpy="0 0 0"/><geometry><sphere radius="0.038"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.13 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.038" length="0.26"/></geometry></collision>
  </link>
  <joint name="LW_theta" type="revolute">
    <parent link="LE"/>
    <child link="LW_theta_link"/>
    <origin xyz="0.26 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3962634" upper="1.22173048" effort="4.03488215" velocity="6"/>
  </joint>
  <link name="LW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="4.5e-07" ixy="0" ixz="0" iyy="4.5e-07" iyz="0" izz="4.5e-07"/>
    </inertial>
  </link>
  <joint name="LW_phi" type="revolute">
    <parent link="LW_theta_link"/>
    <child link="LW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="4.02789252" velocity="6"/>
  </joint>
  <link name="LW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.72033416"/>
      <inertia ixx="0.000324150372" ixy="0" ixz="0" iyy="0.00232908045" iyz="0" izz="0.00232908045"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
  <joint name="RKm_to_RCl" type="fixed">
    <parent link="RKm"/>
    <child link="RCl"/>
    <origin xyz="0 0 0" rpy="-1.57079633 0 -1.57079633"/>
  </joint>
  <link name="RCl">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="2.63280029"/>
      <inertia ixx="0.00329100036" ixy="0" ixz="0" iyy="0.0153580017" iyz="0" izz="0.0153580017"/>
    </inertial>
    <visual><origin xyz="0.125 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.25"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.25 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.125 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.25"/></geometry></collision>
  </link>
  <joint name="RCl_to_RSm" type="fixed">
    <parent link="RCl"/>
    <child link="RSm"/>
    <origin xyz="0.25 0 0" rpy="0 1.57079633 0"/>
  </joint>
  <link name="RSm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="4.5e-07" ixy="0" ixz="0" iyy="4.5e-07" iyz="0" izz="4.5e-07"/>
    </inertial>
  </link>
  <joint name="RS_theta" type="revolute">
    <parent link="RSm"/>
    <child link="RS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.04719755" upper="3.14159265" effort="107.376084" velocity="3.61662826"/>
  </joint>
  <link name="RS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="1.0125e-06" ixy="0" ixz="0" iyy="1.0125e-06" iyz="0" izz="1.0125e-06"/>
    </inertial>
  </link>
  <joint name="RS_phi" type="revolute">
    <parent link="RS_theta_link"/>
    <child link="RS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="107.348494" velocity="3.61662826"/>
  </joint>
  <link name="RS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.55908188"/>
      <inertia ixx="0.00259107041" ixy="0" ixz="0" iyy="0.0204886493" iyz="0" izz="0.0204886493"/>
    </inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.045" length="0.3"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.3 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.15 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.045" length="0.3"/></geometry></collision>
  </link>
  <joint name="RE_theta" type="revolute">
    <parent link="RS"/>
    <child link="RE_theta_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.61799388" effort="30.5178953" velocity="4.66904701"/>
  </joint>
  <link name="RE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="7.22e-07" ixy="0" ixz="0" iyy="7.22e-07" iyz="0" izz="7.22e-07"/>
    </inertial>
  </link>
  <joint name="RE_phi" type="revolute">
    <parent link="RE_theta_link"/>
    <child link="RE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="30.5013409" velocity="4.66904701"/>
  </joint>
  <link name="RE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.58153367"/>
      <inertia ixx="0.00114186731" ixy="0" ixz="0" iyy="0.00948023997" iyz="0" izz="0.00948023997"/>
    </inertial>
    <visual><origin xyz="0.13 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.038" length="0.26"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.038"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.26 0 0" rpy="0 0 0"/><geometry><sphere radius="0.038"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.13 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.038" length="0.26"/></geometry></collision>
  </link>
  <joint name="RW_theta" type="revolute">
    <parent link="RE"/>
    <child link="RW_theta_link"/>
    <origin xyz="0.26 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22173048" upper="1.3962634" effort="4.03488215" velocity="6"/>
  </joint>
  <link name="RW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00125"/>
      <inertia ixx="4.5e-07" ixy="0" ixz="0" iyy="4.5e-07" iyz="0" izz="4.5e-07"/>
    </inertial>
  </link>
  <joint name="RW_phi" type="revolute">
    <parent link="RW_theta_link"/>
    <child link="RW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="4.02789252" velocity="6"/>
  </joint>
  <link name="RW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.72033416"/>
      <inertia ixx="0.000324150372" ixy="0" ixz="0" iyy="0.00232908045" iyz="0" izz="0.00232908045"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
</robot>
