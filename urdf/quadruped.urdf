<?xml version="1.0"?>
<!-- Body 'quadruped' exported by bodymap.urdf: 25 segments, 22 DOFs, 1.6 kg. Generated file; do not edit. -->
<robot name="quadruped">
  <material name="bodymap_segment"><color rgba="0.72 0.74 0.78 1"/></material>
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="trunk_to_FLo" type="fixed">
    <parent link="trunk"/>
    <child link="FLo"/>
    <origin xyz="0 0 0" rpy="0 0 0.655695626"/>
  </joint>
  <link name="FLo">
    <inertial>
      <origin xyz="0.0410030487 0 0" rpy="0 0 0"/>
      <mass value="0.0910328706"/>
      <inertia ixx="1.82065741e-05" ixy="0" ixz="0" iyy="6.0119625e-05" iyz="0" izz="6.0119625e-05"/>
    </inertial>
    <visual><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.0820060973 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry></collision>
  </link>
  <joint name="FLo_to_FLm" type="fixed">
    <parent link="FLo"/>
    <child link="FLm"/>
    <origin xyz="0.0820060973 0 0" rpy="0 1.57079633 0.915100701"/>
  </joint>
  <link name="FLm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="FL1_theta" type="revolute">
    <parent link="FLm"/>
    <child link="FL1_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.00712864" upper="2.26892803" effort="1.62042598" velocity="6"/>
  </joint>
  <link name="FL1_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="8.2944e-09" ixy="0" ixz="0" iyy="8.2944e-09" iyz="0" izz="8.2944e-09"/>
    </inertial>
  </link>
  <joint name="FL1_phi" type="revolute">
    <parent link="FL1_theta_link"/>
    <child link="FL1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174532925" upper="1.53588974" effort="1.62015287" velocity="6"/>
  </joint>
  <link name="FL1">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.0629412194"/>
      <inertia ixx="1.01964775e-05" ixy="0" ixz="0" iyy="3.07992367e-05" iyz="0" izz="3.07992367e-05"/>
    </inertial>
    <visual><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.07 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry></collision>
  </link>
  <joint name="FL2_theta" type="revolute">
    <parent link="FL1"/>
    <child link="FL2_theta_link"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26892803" upper="2.26892803" effort="1.26738655" velocity="6"/>
  </joint>
  <link name="FL2_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="5.0176e-09" ixy="0" ixz="0" iyy="5.0176e-09" iyz="0" izz="5.0176e-09"/>
    </inertial>
  </link>
  <joint name="FL2_phi" type="revolute">
    <parent link="FL2_theta_link"/>
    <child link="FL2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.26724528" velocity="6"/>
  </joint>
  <link name="FL2">
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.0407952348"/>
      <inertia ixx="3.99793301e-06" ixy="0" ixz="0" iyy="2.11217328e-05" iyz="0" izz="2.11217328e-05"/>
    </inertial>
    <visual><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.075 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry></collision>
  </link>
  <joint name="trunk_to_FRo" type="fixed">
    <parent link="trunk"/>
    <child link="FRo"/>
    <origin xyz="0 0 0" rpy="0 0 -0.655695626"/>
  </joint>
  <link name="FRo">
    <inertial>
      <origin xyz="0.0410030487 0 0" rpy="0 0 0"/>
      <mass value="0.0910328706"/>
      <inertia ixx="1.82065741e-05" ixy="0" ixz="0" iyy="6.0119625e-05" iyz="0" izz="6.0119625e-05"/>
    </inertial>
    <visual><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.0820060973 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry></collision>
  </link>
  <joint name="FRo_to_FRm" type="fixed">
    <parent link="FRo"/>
    <child link="FRm"/>
    <origin xyz="0.0820060973 0 0" rpy="0 1.57079633 -0.915100701"/>
  </joint>
  <link name="FRm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="FR1_theta" type="revolute">
    <parent link="FRm"/>
    <child link="FR1_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26892803" upper="2.00712864" effort="1.62042598" velocity="6"/>
  </joint>
  <link name="FR1_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="8.2944e-09" ixy="0" ixz="0" iyy="8.2944e-09" iyz="0" izz="8.2944e-09"/>
    </inertial>
  </link>
  <joint name="FR1_phi" type="revolute">
    <parent link="FR1_theta_link"/>
    <child link="FR1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174532925" upper="1.53588974" effort="1.62015287" velocity="6"/>
  </joint>
  <link name="FR1">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.0629412194"/>
      <inertia ixx="1.01964775e-05" ixy="0" ixz="0" iyy="3.07992367e-05" iyz="0" izz="3.07992367e-05"/>
    </inertial>
    <visual><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.07 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry></collision>
  </link>
  <joint name="FR2_theta" type="revolute">
    <parent link="FR1"/>
    <child link="FR2_theta_link"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26892803" upper="2.26892803" effort="1.26738655" velocity="6"/>
  </joint>
  <link name="FR2_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="5.0176e-09" ixy="0" ixz="0" iyy="5.0176e-09" iyz="0" izz="5.0176e-09"/>
    </inertial>
  </link>
  <joint name="FR2_phi" type="revolute">
    <parent link="FR2_theta_link"/>
    <child link="FR2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.26724528" velocity="6"/>
  </joint>
  <link name="FR2">
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.0407952348"/>
      <inertia ixx="3.99793301e-06" ixy="0" ixz="0" iyy="2.11217328e-05" iyz="0" izz="2.11217328e-05"/>
    </inertial>
    <visual><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.075 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry></collision>
  </link>
  <joint name="trunk_to_FRo~trunk_to_BLo" type="fixed">
    <parent link="trunk"/>
    <child link="BLo"/>
    <origin xyz="0 0 0" rpy="0 0 2.48589703"/>
  </joint>
  <link name="BLo">
    <inertial>
      <origin xyz="0.0410030487 0 0" rpy="0 0 0"/>
      <mass value="0.0910328706"/>
      <inertia ixx="1.82065741e-05" ixy="0" ixz="0" iyy="6.0119625e-05" iyz="0" izz="6.0119625e-05"/>
    </inertial>
    <visual><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.0820060973 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry></collision>
  </link>
  <joint name="BLo_to_BLm" type="fixed">
    <parent link="BLo"/>
    <child link="BLm"/>
    <origin xyz="0.0820060973 0 0" rpy="0 1.57079633 -0.915100701"/>
  </joint>
  <link name="BLm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="BL1_theta" type="revolute">
    <parent link="BLm"/>
    <child link="BL1_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.00712864" upper="2.26892803" effort="1.62042598" velocity="6"/>
  </joint>
  <link name="BL1_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="8.2944e-09" ixy="0" ixz="0" iyy="8.2944e-09" iyz="0" izz="8.2944e-09"/>
    </inertial>
  </link>
  <joint name="BL1_phi" type="revolute">
    <parent link="BL1_theta_link"/>
    <child link="BL1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174532925" upper="1.53588974" effort="1.62015287" velocity="6"/>
  </joint>
  <link name="BL1">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.0629412194"/>
      <inertia ixx="1.01964775e-05" ixy="0" ixz="0" iyy="3.07992367e-05" iyz="0" izz="3.07992367e-05"/>
    </inertial>
    <visual><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.07 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry></collision>
  </link>
  <joint name="BL2_theta" type="revolute">
    <parent link="BL1"/>
    <child link="BL2_theta_link"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26892803" upper="2.26892803" effort="1.26738655" velocity="6"/>
  </joint>
  <link name="BL2_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="5.0176e-09" ixy="0" ixz="0" iyy="5.0176e-09" iyz="0" izz="5.0176e-09"/>
    </inertial>
  </link>
  <joint name="BL2_phi" type="revolute">
    <parent link="BL2_theta_link"/>
    <child link="BL2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.26724528" velocity="6"/>
  </joint>
  <link name="BL2">
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.0407952348"/>
      <inertia ixx="3.99793301e-06" ixy="0" ixz="0" iyy="2.11217328e-05" iyz="0" izz="2.11217328e-05"/>
    </inertial>
    <visual><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.075 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry></collision>
  </link>
  <joint name="trunk_to_FRo~trunk_to_BLo~trunk_to_BRo" type="fixed">
    <parent link="trunk"/>
    <child link="BRo"/>
    <origin xyz="0 0 0" rpy="0 0 -2.48589703"/>
  </joint>
  <link name="BRo">
    <inertial>
      <origin xyz="0.0410030487 0 0" rpy="0 0 0"/>
      <mass value="0.0910328706"/>
      <inertia ixx="1.82065741e-05" ixy="0" ixz="0" iyy="6.0119625e-05" iyz="0" izz="6.0119625e-05"/>
    </inertial>
    <visual><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.0820060973 0 0" rpy="0 0 0"/><geometry><sphere radius="0.02"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0410030487 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.02" length="0.0820060973"/></geometry></collision>
  </link>
  <joint name="BRo_to_BRm" type="fixed">
    <parent link="BRo"/>
    <child link="BRm"/>
    <origin xyz="0.0820060973 0 0" rpy="0 1.57079633 0.915100701"/>
  </joint>
  <link name="BRm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="BR1_theta" type="revolute">
    <parent link="BRm"/>
    <child link="BR1_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26892803" upper="2.00712864" effort="1.62042598" velocity="6"/>
  </joint>
  <link name="BR1_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="8.2944e-09" ixy="0" ixz="0" iyy="8.2944e-09" iyz="0" izz="8.2944e-09"/>
    </inertial>
  </link>
  <joint name="BR1_phi" type="revolute">
    <parent link="BR1_theta_link"/>
    <child link="BR1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.174532925" upper="1.53588974" effort="1.62015287" velocity="6"/>
  </joint>
  <link name="BR1">
    <inertial>
      <origin xyz="0.035 0 0" rpy="0 0 0"/>
      <mass value="0.0629412194"/>
      <inertia ixx="1.01964775e-05" ixy="0" ixz="0" iyy="3.07992367e-05" iyz="0" izz="3.07992367e-05"/>
    </inertial>
    <visual><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.07 0 0" rpy="0 0 0"/><geometry><sphere radius="0.018"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.035 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.018" length="0.07"/></geometry></collision>
  </link>
  <joint name="BR2_theta" type="revolute">
    <parent link="BR1"/>
    <child link="BR2_theta_link"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26892803" upper="2.26892803" effort="1.26738655" velocity="6"/>
  </joint>
  <link name="BR2_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="5.0176e-09" ixy="0" ixz="0" iyy="5.0176e-09" iyz="0" izz="5.0176e-09"/>
    </inertial>
  </link>
  <joint name="BR2_phi" type="revolute">
    <parent link="BR2_theta_link"/>
    <child link="BR2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.261799388" upper="0.261799388" effort="1.26724528" velocity="6"/>
  </joint>
  <link name="BR2">
    <inertial>
      <origin xyz="0.0375 0 0" rpy="0 0 0"/>
      <mass value="0.0407952348"/>
      <inertia ixx="3.99793301e-06" ixy="0" ixz="0" iyy="2.11217328e-05" iyz="0" izz="2.11217328e-05"/>
    </inertial>
    <visual><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.075 0 0" rpy="0 0 0"/><geometry><sphere radius="0.014"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.0375 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.014" length="0.075"/></geometry></collision>
  </link>
  <joint name="trunk_to_chest" type="fixed">
    <parent link="trunk"/>
    <child link="chest"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="chest">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="0.224790069"/>
      <inertia ixx="0.000101155531" ixy="0" ixz="0" iyy="0.000202311062" iyz="0" izz="0.000202311062"/>
    </inertial>
    <visual><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.09 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.09"/></geometry></collision>
  </link>
  <joint name="chest_to_NKm" type="fixed">
    <parent link="chest"/>
    <child link="NKm"/>
    <origin xyz="0.09 0 0" rpy="0 -1.04719755 0"/>
  </joint>
  <link name="NKm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="neck_theta" type="revolute">
    <parent link="NKm"/>
    <child link="neck_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079633" upper="1.57079633" effort="1.78165199" velocity="6"/>
  </joint>
  <link name="neck_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="5.76e-09" ixy="0" ixz="0" iyy="5.76e-09" iyz="0" izz="5.76e-09"/>
    </inertial>
  </link>
  <joint name="neck_phi" type="revolute">
    <parent link="neck_theta_link"/>
    <child link="neck"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="1.04719755" effort="1.78133179" velocity="6"/>
  </joint>
  <link name="neck">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <mass value="0.0499533487"/>
      <inertia ixx="5.61975173e-06" ixy="0" ixz="0" iyy="2.94516619e-05" iyz="0" izz="2.94516619e-05"/>
    </inertial>
    <visual><origin xyz="0.04 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.015" length="0.08"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.015"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.08 0 0" rpy="0 0 0"/><geometry><sphere radius="0.015"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.04 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.015" length="0.08"/></geometry></collision>
  </link>
  <joint name="neck_to_HDm" type="fixed">
    <parent link="neck"/>
    <child link="HDm"/>
    <origin xyz="0.08 0 0" rpy="0 1.04719755 0"/>
  </joint>
  <link name="HDm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="head_theta" type="revolute">
    <parent link="HDm"/>
    <child link="head_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398163" upper="0.785398163" effort="0.810577055" velocity="6"/>
  </joint>
  <link name="head_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="3.136e-08" ixy="0" ixz="0" iyy="3.136e-08" iyz="0" izz="3.136e-08"/>
    </inertial>
  </link>
  <joint name="head_phi" type="revolute">
    <parent link="head_theta_link"/>
    <child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="0.785398163" effort="0.810407538" velocity="6"/>
  </joint>
  <link name="head">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="0.305964261"/>
      <inertia ixx="0.00018740311" ixy="0" ixz="0" iyy="0.000300227431" iyz="0" izz="0.000300227431"/>
    </inertial>
    <visual><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.035" length="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.035"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.09 0 0" rpy="0 0 0"/><geometry><sphere radius="0.035"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.035" length="0.09"/></geometry></collision>
  </link>
  <joint name="trunk_to_rear" type="fixed">
    <parent link="trunk"/>
    <child link="rear"/>
    <origin xyz="0 0 0" rpy="0 0 3.14159265"/>
  </joint>
  <link name="rear">
    <inertial>
      <origin xyz="0.045 0 0" rpy="0 0 0"/>
      <mass value="0.224790069"/>
      <inertia ixx="0.000101155531" ixy="0" ixz="0" iyy="0.000202311062" iyz="0" izz="0.000202311062"/>
    </inertial>
    <visual><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.09"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.09 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.045 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.03" length="0.09"/></geometry></collision>
  </link>
  <joint name="rear_to_TLm" type="fixed">
    <parent link="rear"/>
    <child link="TLm"/>
    <origin xyz="0.09 0 0" rpy="0 -0.523598776 0"/>
  </joint>
  <link name="TLm">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="2.304e-08" ixy="0" ixz="0" iyy="2.304e-08" iyz="0" izz="2.304e-08"/>
    </inertial>
  </link>
  <joint name="tail_theta" type="revolute">
    <parent link="TLm"/>
    <child link="tail_theta_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.04719755" upper="1.04719755" effort="0.0336042394" velocity="6"/>
  </joint>
  <link name="tail_theta_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="6.4e-05"/>
      <inertia ixx="1.6384e-09" ixy="0" ixz="0" iyy="1.6384e-09" iyz="0" izz="1.6384e-09"/>
    </inertial>
  </link>
  <joint name="tail_phi" type="revolute">
    <parent link="tail_theta_link"/>
    <child link="tail"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.523598776" upper="1.04719755" effort="0.0334535578" velocity="6"/>
  </joint>
  <link name="tail">
    <inertial>
      <origin xyz="0.04 0 0" rpy="0 0 0"/>
      <mass value="0.0142089525"/>
      <inertia ixx="4.54686481e-07" ixy="0" ixz="0" iyy="7.80545125e-06" iyz="0" izz="7.80545125e-06"/>
    </inertial>
    <visual><origin xyz="0.04 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.008" length="0.08"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry><material name="bodymap_segment"/></visual>
    <visual><origin xyz="0.08 0 0" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry><material name="bodymap_segment"/></visual>
    <collision><origin xyz="0.04 0 0" rpy="0 1.57079633 0"/><geometry><cylinder radius="0.008" length="0.08"/></geometry></collision>
  </link>
</robot>
