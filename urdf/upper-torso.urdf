<?xml version="1.0"?>
<!-- Body 'upper-torso' exported by bodymap.urdf: 14 segments, 16 DOFs, 40 kg. Generated file; do not edit. -->
<robot name="upper-torso">
  <material name="bodymap_segment"><color rgba="0.72 0.74 0.78 1"/></material>
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="1.02857143e-06" ixy="0" ixz="0" iyy="1.02857143e-06" iyz="0" izz="1.02857143e-06"/>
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
      <mass value="0.00285714286"/>
      <inertia ixx="1.02857143e-06" ixy="0" ixz="0" iyy="1.02857143e-06" iyz="0" izz="1.02857143e-06"/>
    </inertial>
  </link>
  <joint name="torso_theta" type="revolute">
    <parent link="TRm"/>
    <child link="torso_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.523598776" upper="0.523598776" effort="1706.69615" velocity="3"/>
  </joint>
  <link name="torso_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="1.64571429e-05" ixy="0" ixz="0" iyy="1.64571429e-05" iyz="0" izz="1.64571429e-05"/>
    </inertial>
  </link>
  <joint name="torso_phi" type="revolute">
    <parent link="torso_theta_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="0.34906585" effort="1706.57423" velocity="3"/>
  </joint>
  <link name="torso">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="22.2411356"/>
      <inertia ixx="0.160136176" ixy="0" ixz="0" iyy="0.543425079" iyz="0" izz="0.543425079"/>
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
    <limit lower="-0.698131701" upper="0.698131701" effort="66.2990834" velocity="5.71839138"/>
  </joint>
  <link name="head_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="9.25714286e-06" ixy="0" ixz="0" iyy="9.25714286e-06" iyz="0" izz="9.25714286e-06"/>
    </inertial>
  </link>
  <joint name="head_phi" type="revolute">
    <parent link="head_theta_link"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="66.2738577" velocity="5.71839138"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="7.50638325"/>
      <inertia ixx="0.0304008522" ixy="0" ixz="0" iyy="0.0714983005" iyz="0" izz="0.0714983005"/>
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
      <mass value="1.5445233"/>
      <inertia ixx="0.00193065413" ixy="0" ixz="0" iyy="0.00611373807" iyz="0" izz="0.00611373807"/>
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
      <mass value="0.00285714286"/>
      <inertia ixx="1.02857143e-06" ixy="0" ixz="0" iyy="1.02857143e-06" iyz="0" izz="1.02857143e-06"/>
    </inertial>
  </link>
  <joint name="LS_theta" type="revolute">
    <parent link="LSm"/>
    <child link="LS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="1.04719755" effort="78.8682622" velocity="3.61662826"/>
  </joint>
  <link name="LS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="2.31428571e-06" ixy="0" ixz="0" iyy="2.31428571e-06" iyz="0" izz="2.31428571e-06"/>
    </inertial>
  </link>
  <joint name="LS_phi" type="revolute">
    <parent link="LS_theta_link"/>
    <child link="LS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="78.8051979" velocity="3.61662826"/>
  </joint>
  <link name="LS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.87659581"/>
      <inertia ixx="0.00190005326" ixy="0" ixz="0" iyy="0.0150244952" iyz="0" izz="0.0150244952"/>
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
    <limit lower="-2.61799388" upper="0" effort="22.4304221" velocity="4.66904701"/>
  </joint>
  <link name="LE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="1.65028571e-06" ixy="0" ixz="0" iyy="1.65028571e-06" iyz="0" izz="1.65028571e-06"/>
    </inertial>
  </link>
  <joint name="LE_phi" type="revolute">
    <parent link="LE_theta_link"/>
    <child link="LE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="22.3925835" velocity="4.66904701"/>
  </joint>
  <link name="LE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.15975166"/>
      <inertia ixx="0.000837340697" ixy="0" ixz="0" iyy="0.00695193802" iyz="0" izz="0.00695193802"/>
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
    <limit lower="-1.3962634" upper="1.22173048" effort="2.96966303" velocity="6"/>
  </joint>
  <link name="LW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="1.02857143e-06" ixy="0" ixz="0" iyy="1.02857143e-06" iyz="0" izz="1.02857143e-06"/>
    </inertial>
  </link>
  <joint name="LW_phi" type="revolute">
    <parent link="LW_theta_link"/>
    <child link="LW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="2.95368674" velocity="6"/>
  </joint>
  <link name="LW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.528226969"/>
      <inertia ixx="0.000237702136" ixy="0" ixz="0" iyy="0.00170793387" iyz="0" izz="0.00170793387"/>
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
      <mass value="1.5445233"/>
      <inertia ixx="0.00193065413" ixy="0" ixz="0" iyy="0.00611373807" iyz="0" izz="0.00611373807"/>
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
      <mass value="0.00285714286"/>
      <inertia ixx="1.02857143e-06" ixy="0" ixz="0" iyy="1.02857143e-06" iyz="0" izz="1.02857143e-06"/>
    </inertial>
  </link>
  <joint name="RS_theta" type="revolute">
    <parent link="RSm"/>
    <child link="RS_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.04719755" upper="3.14159265" effort="78.8682622" velocity="3.61662826"/>
  </joint>
  <link name="RS_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="2.31428571e-06" ixy="0" ixz="0" iyy="2.31428571e-06" iyz="0" izz="2.31428571e-06"/>
    </inertial>
  </link>
  <joint name="RS_phi" type="revolute">
    <parent link="RS_theta_link"/>
    <child link="RS"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="2.96705973" effort="78.8051979" velocity="3.61662826"/>
  </joint>
  <link name="RS">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.87659581"/>
      <inertia ixx="0.00190005326" ixy="0" ixz="0" iyy="0.0150244952" iyz="0" izz="0.0150244952"/>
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
    <limit lower="0" upper="2.61799388" effort="22.4304221" velocity="4.66904701"/>
  </joint>
  <link name="RE_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="1.65028571e-06" ixy="0" ixz="0" iyy="1.65028571e-06" iyz="0" izz="1.65028571e-06"/>
    </inertial>
  </link>
  <joint name="RE_phi" type="revolute">
    <parent link="RE_theta_link"/>
    <child link="RE"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="22.3925835" velocity="4.66904701"/>
  </joint>
  <link name="RE">
    <inertial>
      <origin xyz="0.13 0 0" rpy="0 0 0"/>
      <mass value="1.15975166"/>
      <inertia ixx="0.000837340697" ixy="0" ixz="0" iyy="0.00695193802" iyz="0" izz="0.00695193802"/>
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
    <limit lower="-1.22173048" upper="1.3962634" effort="2.96966303" velocity="6"/>
  </joint>
  <link name="RW_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.00285714286"/>
      <inertia ixx="1.02857143e-06" ixy="0" ixz="0" iyy="1.02857143e-06" iyz="0" izz="1.02857143e-06"/>
    </inertial>
  </link>
  <joint name="RW_phi" type="revolute">
    <parent link="RW_theta_link"/>
    <child link="RW"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="2.95368674" velocity="6"/>
  </joint>
  <link name="RW">
    <inertial>
      <origin xyz="0.095 0 0" rpy="0 0 0"/>
      <mass value="0.528226969"/>
      <inertia ixx="0.000237702136" ixy="0" ixz="0" iyy="0.00170793387" iyz="0" izz="0.00170793387"/>
    </inertial>
    <visual><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.19 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.095 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.19"/></geometry></collision>
  </link>
</robot>
