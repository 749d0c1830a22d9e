<?xml version="1.0"?>
<!-- Body 'dual-arm' exported by bodymap.urdf: 11 segments, 12 DOFs, 15 kg. Generated file; do not edit. -->
<robot name="dual-arm">
  <material name="bodymap_segment"><color rgba="0.72 0.74 0.78 1"/></material>
  <link name="rack">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="4.90909091e-07" ixy="0" ixz="0" iyy="4.90909091e-07" iyz="0" izz="4.90909091e-07"/>
    </inertial>
  </link>
  <joint name="rack_to_LCl" type="fixed">
    <parent link="rack"/>
    <child link="LCl"/>
    <origin xyz="0 0 0" rpy="0 1.57079633 1.57079633"/>
  </joint>
  <link name="LCl">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="2.63284022"/>
      <inertia ixx="0.00329105027" ixy="0" ixz="0" iyy="0.0153582346" iyz="0" izz="0.0153582346"/>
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
      <mass value="0.00136363636"/>
      <inertia ixx="4.90909091e-07" ixy="0" ixz="0" iyy="4.90909091e-07" iyz="0" izz="4.90909091e-07"/>
    </inertial>
  </link>
  <joint name="LS_theta" type="revolute">
    <parent link="LSm"/>
    <child link="LS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="1.04719755" effort="107.385236" velocity="3.61662826"/>
  </joint>
  <link name="LS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="1.10454545e-06" ixy="0" ixz="0" iyy="1.10454545e-06" iyz="0" izz="1.10454545e-06"/>
    </inertial>
  </link>
  <joint name="LS_phi" type="revolute">
    <parent link="LS_theta_link"/>
    <child link="LS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="107.355137" velocity="3.61662826"/>
  </joint>
  <link name="LS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.55912069"/>
      <inertia ixx="0.0025911097" ixy="0" ixz="0" iyy="0.02048896" iyz="0" izz="0.02048896"/>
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
    <limit lower="-2.61799388" upper="0" effort="30.5213675" velocity="4.66904701"/>
  </joint>
  <link name="LE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="7.87636364e-07" ixy="0" ixz="0" iyy="7.87636364e-07" iyz="0" izz="7.87636364e-07"/>
    </inertial>
  </link>
  <joint name="LE_phi" type="revolute">
    <parent link="LE_theta_link"/>
    <child link="LE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="30.5033081" velocity="4.66904701"/>
  </joint>
  <link name="LE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.58155765"/>
      <inertia ixx="0.00114188462" ixy="0" ixz="0" iyy="0.00948038373" iyz="0" izz="0.00948038373"/>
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
    <limit lower="-1.3962634" upper="1.22173048" effort="4.03557865" velocity="6"/>
  </joint>
  <link name="LW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="4.90909091e-07" ixy="0" ixz="0" iyy="4.90909091e-07" iyz="0" izz="4.90909091e-07"/>
    </inertial>
  </link>
  <joint name="LW_phi" type="revolute">
    <parent link="LW_theta_link"/>
    <child link="LW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="4.0279536" velocity="6"/>
  </joint>
  <link name="LW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.720345083"/>
      <inertia ixx="0.000324155287" ixy="0" ixz="0" iyy="0.00232911577" iyz="0" izz="0.00232911577"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
  <joint name="rack_to_RCl" type="fixed">
    <parent link="rack"/>
    <child link="RCl"/>
    <origin xyz="0 0 0" rpy="0 1.57079633 -1.57079633"/>
  </joint>
  <link name="RCl">
    <inertial>
      <origin xyz="0.125 0 0" rpy="0 0 0"/>
      <mass value="2.63284022"/>
      <inertia ixx="0.00329105027" ixy="0" ixz="0" iyy="0.0153582346" iyz="0" izz="0.0153582346"/>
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
      <mass value="0.00136363636"/>
      <inertia ixx="4.90909091e-07" ixy="0" ixz="0" iyy="4.90909091e-07" iyz="0" izz="4.90909091e-07"/>
    </inertial>
  </link>
  <joint name="RS_theta" type="revolute">
    <parent link="RSm"/>
    <child link="RS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.04719755" upper="3.14159265" effort="107.385236" velocity="3.61662826"/>
  </joint>
  <link name="RS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="1.10454545e-06" ixy="0" ixz="0" iyy="1.10454545e-06" iyz="0" izz="1.10454545e-06"/>
    </inertial>
  </link>
  <joint name="RS_phi" type="revolute">
    <parent link="RS_theta_link"/>
    <child link="RS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="107.355137" velocity="3.61662826"/>
  </joint>
  <link name="RS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.55912069"/>
      <inertia ixx="0.0025911097" ixy="0" ixz="0" iyy="0.02048896" iyz="0" izz="0.02048896"/>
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
    <limit lower="0" upper="2.61799388" effort="30.5213675" velocity="4.66904701"/>
  </joint>
  <link name="RE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="7.87636364e-07" ixy="0" ixz="0" iyy="7.87636364e-07" iyz="0" izz="7.87636364e-07"/>
    </inertial>
  </link>
  <joint name="RE_phi" type="revolute">
    <parent link="RE_theta_link"/>
    <child link="RE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="30.5033081" velocity="4.66904701"/>
  </joint>
  <link name="RE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.58155765"/>
      <inertia ixx="0.00114188462" ixy="0" ixz="0" iyy="0.00948038373" iyz="0" izz="0.00948038373"/>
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
    <limit lower="-1.22173048" upper="1.3962634" effort="4.03557865" velocity="6"/>
  </joint>
  <link name="RW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00136363636"/>
      <inertia ixx="4.90909091e-07" ixy="0" ixz="0" iyy="4.90909091e-07" iyz="0" izz="4.90909091e-07"/>
    </inertial>
  </link>
  <joint name="RW_phi" type="revolute">
    <parent link="RW_theta_link"/>
    <child link="RW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="4.0279536" velocity="6"/>
  </joint>
  <link name="RW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.720345083"/>
      <inertia ixx="0.000324155287" ixy="0" ixz="0" iyy="0.00232911577" iyz="0" izz="0.00232911577"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
</robot>
