<?xml version="1.0"?>
<!-- Body 'humanoid' exported by bodymap.urdf: 28 segments, 28 DOFs, 70 kg. Generated file; do not edit. -->
<robot name="humanoid">
  <material name="bodymap_segment"><color rgba="0.72 0.74 0.78 1"/></material>
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="waist_to_TRm" type="fixed">
    <parent link="waist"/>
    <child link="TRm"/>
    <origin xyz="0 0 0" rpy="0 -1.57079633 0"/>
  </joint>
  <link name="TRm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="torso_theta" type="revolute">
    <parent link="TRm"/>
    <child link="torso_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523598776" upper="0.523598776" effort="1819.33127" velocity="3"/>
  </joint>
  <link name="torso_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="1.44e-05" ixy="0" ixz="0" iyy="1.44e-05" iyz="0" izz="1.44e-05"/>
    </inertial>
  </link>
  <joint name="torso_phi" type="revolute">
    <parent link="torso_theta_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="0.34906585" effort="1819.22458" velocity="3"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="23.7119984"/>
      <inertia ixx="0.170726388" ixy="0" ixz="0" iyy="0.57936316" iyz="0" izz="0.57936316"/>
    </inertial>
    <visual><origin xyz="0.25 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.12" length="0.5"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.12"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.5 0 0" rpy="0 0 0"/><geometry><sphere radius="0.12"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.25 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.12" length="0.5"/></geometry></collision>
  </link>
  <joint name="head_theta" type="revolute">
    <parent link="torso"/>
    <child link="head_theta_link"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.698131701" upper="0.698131701" effort="70.6787889" velocity="5.71839138"/>
  </joint>
  <link name="head_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="8.1e-06" ixy="0" ixz="0" iyy="8.1e-06" iyz="0" izz="8.1e-06"/>
    </inertial>
  </link>
  <joint name="head_phi" type="revolute">
    <parent link="head_theta_link"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="70.6567164" velocity="5.71839138"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="8.00279945"/>
      <inertia ixx="0.0324113378" ixy="0" ixz="0" iyy="0.0762266648" iyz="0" izz="0.0762266648"/>
    </inertial>
    <visual><origin xyz="0.15 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.09" length="0.3"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.3 0 0" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.15 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.09" length="0.3"/></geometry></collision>
  </link>
  <joint name="torso_to_LCl" type="fixed">
    <parent link="torso"/>
    <child link="LCl"/>
    <origin xyz="0.5 0 0" rpy="1.57079633 0 1.57079633"/>
  </joint>
  <link name="LCl">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.64666655"/>
      <inertia ixx="0.00205833319" ixy="0" ixz="0" iyy="0.00651805511" iyz="0" izz="0.00651805511"/>
    </inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.1 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
  </link>
  <joint name="LCl_to_LSm" type="fixed">
    <parent link="LCl"/>
    <child link="LSm"/>
    <origin xyz="0.2 0 0" rpy="0 1.57079633 0"/>
  </joint>
  <link name="LSm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="LS_theta" type="revolute">
    <parent link="LSm"/>
    <child link="LS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="1.04719755" effort="84.0478599" velocity="3.61662826"/>
  </joint>
  <link name="LS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="2.025e-06" ixy="0" ixz="0" iyy="2.025e-06" iyz="0" izz="2.025e-06"/>
    </inertial>
  </link>
  <joint name="LS_phi" type="revolute">
    <parent link="LS_theta_link"/>
    <child link="LS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="83.9926786" velocity="3.61662826"/>
  </joint>
  <link name="LS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.00069986"/>
      <inertia ixx="0.00202570861" ixy="0" ixz="0" iyy="0.0160181033" iyz="0" izz="0.0160181033"/>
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
    <limit lower="-2.61799388" upper="0" effort="23.8993385" velocity="4.66904701"/>
  </joint>
  <link name="LE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="1.444e-06" ixy="0" ixz="0" iyy="1.444e-06" iyz="0" izz="1.444e-06"/>
    </inertial>
  </link>
  <joint name="LE_phi" type="revolute">
    <parent link="LE_theta_link"/>
    <child link="LE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="23.8662298" velocity="4.66904701"/>
  </joint>
  <link name="LE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.23644898"/>
      <inertia ixx="0.000892716165" ixy="0" ixz="0" iyy="0.00741168735" iyz="0" izz="0.00741168735"/>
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
    <limit lower="-1.3962634" upper="1.22173048" effort="3.16300081" velocity="6"/>
  </joint>
  <link name="LW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="LW_phi" type="revolute">
    <parent link="LW_theta_link"/>
    <child link="LW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="3.14902156" velocity="6"/>
  </joint>
  <link name="LW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.563159961"/>
      <inertia ixx="0.000253421983" ixy="0" ixz="0" iyy="0.00182088388" iyz="0" izz="0.00182088388"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
  <joint name="torso_to_RCl" type="fixed">
    <parent link="torso"/>
    <child link="RCl"/>
    <origin xyz="0.5 0 0" rpy="-1.57079633 0 -1.57079633"/>
  </joint>
  <link name="RCl">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.64666655"/>
      <inertia ixx="0.00205833319" ixy="0" ixz="0" iyy="0.00651805511" iyz="0" izz="0.00651805511"/>
    </inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.1 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
  </link>
  <joint name="RCl_to_RSm" type="fixed">
    <parent link="RCl"/>
    <child link="RSm"/>
    <origin xyz="0.2 0 0" rpy="0 1.57079633 0"/>
  </joint>
  <link name="RSm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="RS_theta" type="revolute">
    <parent link="RSm"/>
    <child link="RS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.04719755" upper="3.14159265" effort="84.0478599" velocity="3.61662826"/>
  </joint>
  <link name="RS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="2.025e-06" ixy="0" ixz="0" iyy="2.025e-06" iyz="0" izz="2.025e-06"/>
    </inertial>
  </link>
  <joint name="RS_phi" type="revolute">
    <parent link="RS_theta_link"/>
    <child link="RS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="83.9926786" velocity="3.61662826"/>
  </joint>
  <link name="RS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="2.00069986"/>
      <inertia ixx="0.00202570861" ixy="0" ixz="0" iyy="0.0160181033" iyz="0" izz="0.0160181033"/>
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
    <limit lower="0" upper="2.61799388" effort="23.8993385" velocity="4.66904701"/>
  </joint>
  <link name="RE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="1.444e-06" ixy="0" ixz="0" iyy="1.444e-06" iyz="0" izz="1.444e-06"/>
    </inertial>
  </link>
  <joint name="RE_phi" type="revolute">
    <parent link="RE_theta_link"/>
    <child link="RE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="23.8662298" velocity="4.66904701"/>
  </joint>
  <link name="RE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.23644898"/>
      <inertia ixx="0.000892716165" ixy="0" ixz="0" iyy="0.00741168735" iyz="0" izz="0.00741168735"/>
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
    <limit lower="-1.22173048" upper="1.3962634" effort="3.16300081" velocity="6"/>
  </joint>
  <link name="RW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="RW_phi" type="revolute">
    <parent link="RW_theta_link"/>
    <child link="RW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="3.14902156" velocity="6"/>
  </joint>
  <link name="RW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.563159961"/>
      <inertia ixx="0.000253421983" ixy="0" ixz="0" iyy="0.00182088388" iyz="0" izz="0.00182088388"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
  <joint name="waist_to_TRm~waist_to_LPv" type="fixed">
    <parent link="waist"/>
    <child link="LPv"/>
    <origin xyz="0 0 0" rpy="0 0 1.57079633"/>
  </joint>
  <link name="LPv">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="1.4523599"/>
      <inertia ixx="0.00355828176" ixy="0" ixz="0" iyy="0.00275948381" iyz="0" izz="0.00275948381"/>
    </inertial>
    <visual><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.09 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.09"/></geometry></collision>
  </link>
  <joint name="LPv_to_LHm" type="fixed">
    <parent link="LPv"/>
    <child link="LHm"/>
    <origin xyz="0.09 0 0" rpy="0 1.57079633 0"/>
  </joint>
  <link name="LHm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="LH_theta" type="revolute">
    <parent link="LHm"/>
    <child link="LH_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951" upper="0.523598776" effort="612.588846" velocity="3"/>
  </joint>
  <link name="LH_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="4.9e-06" ixy="0" ixz="0" iyy="4.9e-06" iyz="0" izz="4.9e-06"/>
    </inertial>
  </link>
  <joint name="LH_phi" type="revolute">
    <parent link="LH_theta_link"/>
    <child link="LH"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="1.04719755" effort="612.505706" velocity="3"/>
  </joint>
  <link name="LH">
    <inertial>
      <origin xyz="0.215 0 0" rpy="0 0 0"/>
      <mass value="6.93905286"/>
      <inertia ixx="0.0170006795" ixy="0" ixz="0" iyy="0.115419579" iyz="0" izz="0.115419579"/>
    </inertial>
    <visual><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.43"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.43 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.43"/></geometry></collision>
  </link>
  <joint name="LK_theta" type="revolute">
    <parent link="LH"/>
    <child link="LK_theta_link"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.61799388" effort="314.870071" velocity="3.74356591"/>
  </joint>
  <link name="LK_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="2.5e-06" ixy="0" ixz="0" iyy="2.5e-06" iyz="0" izz="2.5e-06"/>
    </inertial>
  </link>
  <joint name="LK_phi" type="revolute">
    <parent link="LK_theta_link"/>
    <child link="LK"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="314.818569" velocity="3.74356591"/>
  </joint>
  <link name="LK">
    <inertial>
      <origin xyz="0.215 0 0" rpy="0 0 0"/>
      <mass value="3.54033309"/>
      <inertia ixx="0.00442541636" ixy="0" ixz="0" iyy="0.0567633405" iyz="0" izz="0.0567633405"/>
    </inertial>
    <visual><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.43"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.43 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.43"/></geometry></collision>
  </link>
  <joint name="LAn_theta" type="revolute">
    <parent link="LK"/>
    <child link="LAn_theta_link"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.34906585" upper="0.785398163" effort="219.847179" velocity="6"/>
  </joint>
  <link name="LAn_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="1.6e-06" ixy="0" ixz="0" iyy="1.6e-06" iyz="0" izz="1.6e-06"/>
    </inertial>
  </link>
  <joint name="LAn_phi" type="revolute">
    <parent link="LAn_theta_link"/>
    <child link="LAn"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.436332313" upper="0.436332313" effort="219.827313" velocity="6"/>
  </joint>
  <link name="LAn">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.368853308"/>
      <inertia ixx="0.000295082646" ixy="0" ixz="0" iyy="0.000298156424" iyz="0" izz="0.000298156424"/>
    </inertial>
    <visual><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.07 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.07"/></geometry></collision>
  </link>
  <joint name="LAn_to_LFt" type="fixed">
    <parent link="LAn"/>
    <child link="LFt"/>
    <origin xyz="0.07 0 0" rpy="1.57079633 0 -1.57079633"/>
  </joint>
  <link name="LFt">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.05386659"/>
      <inertia ixx="0.000843093275" ixy="0" ixz="0" iyy="0.00393443529" iyz="0" izz="0.00393443529"/>
    </inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.2"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.1 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.09 0.08"/></geometry></collision>
  </link>
  <joint name="LAn_to_LHl" type="fixed">
    <parent link="LAn"/>
    <child link="LHl"/>
    <origin xyz="0.07 0 0" rpy="-1.57079633 0 1.57079633"/>
  </joint>
  <link name="LHl">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.316159978"/>
      <inertia ixx="0.000252927983" ixy="0" ixz="0" iyy="0.000221311985" iyz="0" izz="0.000221311985"/>
    </inertial>
    <visual><origin xyz="0.03 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.06"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.06 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.03 0 0" rpy="0 0 0"/><geometry><box size="0.06 0.09 0.08"/></geometry></collision>
  </link>
  <joint name="waist_to_TRm~waist_to_LPv~waist_to_RPv" type="fixed">
    <parent link="waist"/>
    <child link="RPv"/>
    <origin xyz="0 0 0" rpy="0 0 -1.57079633"/>
  </joint>
  <link name="RPv">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="1.4523599"/>
      <inertia ixx="0.00355828176" ixy="0" ixz="0" iyy="0.00275948381" iyz="0" izz="0.00275948381"/>
    </inertial>
    <visual><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.09 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.09"/></geometry></collision>
  </link>
  <joint name="RPv_to_RHm" type="fixed">
    <parent link="RPv"/>
    <child link="RHm"/>
    <origin xyz="0.09 0 0" rpy="0 1.57079633 0"/>
  </joint>
  <link name="RHm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="9e-07" ixy="0" ixz="0" iyy="9e-07" iyz="0" izz="9e-07"/>
    </inertial>
  </link>
  <joint name="RH_theta" type="revolute">
    <parent link="RHm"/>
    <child link="RH_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523598776" upper="2.0943951" effort="612.588846" velocity="3"/>
  </joint>
  <link name="RH_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="4.9e-06" ixy="0" ixz="0" iyy="4.9e-06" iyz="0" izz="4.9e-06"/>
    </inertial>
  </link>
  <joint name="RH_phi" type="revolute">
    <parent link="RH_theta_link"/>
    <child link="RH"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="1.04719755" effort="612.505706" velocity="3"/>
  </joint>
  <link name="RH">
    <inertial>
      <origin xyz="0.215 0 0" rpy="0 0 0"/>
      <mass value="6.93905286"/>
      <inertia ixx="0.0170006795" ixy="0" ixz="0" iyy="0.115419579" iyz="0" izz="0.115419579"/>
    </inertial>
    <visual><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.43"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.43 0 0" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.07" length="0.43"/></geometry></collision>
  </link>
  <joint name="RK_theta" type="revolute">
    <parent link="RH"/>
    <child link="RK_theta_link"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.61799388" upper="0" effort="314.870071" velocity="3.74356591"/>
  </joint>
  <link name="RK_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="2.5e-06" ixy="0" ixz="0" iyy="2.5e-06" iyz="0" izz="2.5e-06"/>
    </inertial>
  </link>
  <joint name="RK_phi" type="revolute">
    <parent link="RK_theta_link"/>
    <child link="RK"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="314.818569" velocity="3.74356591"/>
  </joint>
  <link name="RK">
    <inertial>
      <origin xyz="0.215 0 0" rpy="0 0 0"/>
      <mass value="3.54033309"/>
      <inertia ixx="0.00442541636" ixy="0" ixz="0" iyy="0.0567633405" iyz="0" izz="0.0567633405"/>
    </inertial>
    <visual><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.43"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.43 0 0" rpy="0 0 0"/><geometry><sphere radius="0.05"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.215 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.05" length="0.43"/></geometry></collision>
  </link>
  <joint name="RAn_theta" type="revolute">
    <parent link="RK"/>
    <child link="RAn_theta_link"/>
    <origin xyz="0.43 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398163" upper="0.34906585" effort="219.847179" velocity="6"/>
  </joint>
  <link name="RAn_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0025"/>
      <inertia ixx="1.6e-06" ixy="0" ixz="0" iyy="1.6e-06" iyz="0" izz="1.6e-06"/>
    </inertial>
  </link>
  <joint name="RAn_phi" type="revolute">
    <parent link="RAn_theta_link"/>
    <child link="RAn"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.436332313" upper="0.436332313" effort="219.827313" velocity="6"/>
  </joint>
  <link name="RAn">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.368853308"/>
      <inertia ixx="0.000295082646" ixy="0" ixz="0" iyy="0.000298156424" iyz="0" izz="0.000298156424"/>
    </inertial>
    <visual><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.07 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.07"/></geometry></collision>
  </link>
  <joint name="RAn_to_RFt" type="fixed">
    <parent link="RAn"/>
    <child link="RFt"/>
    <origin xyz="0.07 0 0" rpy="-1.57079633 0 1.57079633"/>
  </joint>
  <link name="RFt">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.05386659"/>
      <inertia ixx="0.000843093275" ixy="0" ixz="0" iyy="0.00393443529" iyz="0" izz="0.00393443529"/>
    </inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.2"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.2 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.1 0 0" rpy="0 0 0"/><geometry><box size="0.2 0.09 0.08"/></geometry></collision>
  </link>
  <joint name="RAn_to_RHl" type="fixed">
    <parent link="RAn"/>
    <child link="RHl"/>
    <origin xyz="0.07 0 0" rpy="1.57079633 0 -1.57079633"/>
  </joint>
  <link name="RHl">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.316159978"/>
      <inertia ixx="0.000252927983" ixy="0" ixz="0" iyy="0.000221311985" iyz="0" izz="0.000221311985"/>
    </inertial>
    <visual><origin xyz="0.03 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.04" length="0.06"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.06 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.03 0 0" rpy="0 0 0"/><geometry><box size="0.06 0.09 0.08"/></geometry></collision>
  </link>
</robot>
