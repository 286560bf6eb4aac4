<?xml version="1.0"?>
<!--
  Franka Research 3 (FR3), built from Franka's published kinematic parameters (modified,
  proximal DH: T(i-1, i) = Rx(alpha) Tx(a) Rz(theta) Tz(d)):

    joint   a        d       alpha
      1     0        0.333     0
      2     0        0       -90
      3     0        0.316    90
      4     0.0825   0        90
      5    -0.0825   0.384   -90
      6     0        0        90
      7     0.088    0        90
    flange  0        0.107     0     (fr3_link8, fixed to fr3_link7)

  Joint i turns about z of fr3_link{i}; a joint's origin is Tr(a, -d sin(alpha), d cos(alpha))
  Rx(alpha) in its parent.  Joint limits, speeds and torques are the FR3 datasheet's.
  fr3_link8 (the flange) is ARM.  The collision shapes are simple cylinders and capsules
  around the links (not Franka's meshes); the masses and inertias are nominal (the workcell
  uses the kinematics only).  Units: metres, radians.  The root link fr3_link0 is welded to
  the world by the workcell (docs/scene.md).
-->
<robot name="fr3">
  <link name="fr3_link0">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link0_visual1"><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.2"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link0_collision1"><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.2"/></geometry></collision>
  </link>
  <link name="fr3_link1">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link1_visual1"><origin xyz="0 0 -0.065" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.13"/></geometry><material name="fr3_1"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision name="fr3_link1_collision1"><origin xyz="0 0 -0.065" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.13"/></geometry></collision>
  </link>
  <link name="fr3_link2">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link2_visual1"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.14"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link2_collision1"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.07" length="0.14"/></geometry></collision>
    <visual name="fr3_link2_visual2"><origin xyz="0 -0.147 0" rpy="0 -1.5707963267949 1.5707963267949"/><geometry><capsule radius="0.06" length="0.14"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link2_collision2"><origin xyz="0 -0.147 0" rpy="0 -1.5707963267949 1.5707963267949"/><geometry><capsule radius="0.06" length="0.14"/></geometry></collision>
  </link>
  <link name="fr3_link3">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link3_visual1"><origin xyz="0 0 -0.0445" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.089"/></geometry><material name="fr3_1"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision name="fr3_link3_collision1"><origin xyz="0 0 -0.0445" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.089"/></geometry></collision>
    <visual name="fr3_link3_visual2"><origin xyz="0.04125 0 0" rpy="0 1.5707963267949 0"/><geometry><capsule radius="0.055" length="0.0825"/></geometry><material name="fr3_1"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision name="fr3_link3_collision2"><origin xyz="0.04125 0 0" rpy="0 1.5707963267949 0"/><geometry><capsule radius="0.055" length="0.0825"/></geometry></collision>
  </link>
  <link name="fr3_link4">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link4_visual1"><origin xyz="0 0 0" rpy="3.14159265358979 0 3.14159265358979"/><geometry><cylinder radius="0.06" length="0.12"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link4_collision1"><origin xyz="0 0 0" rpy="3.14159265358979 0 3.14159265358979"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
    <visual name="fr3_link4_visual2"><origin xyz="-0.02375 0.043 0" rpy="-1.06616939423592 -1.5707963267949 0"/><geometry><capsule radius="0.05" length="0.0982458650529374"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link4_collision2"><origin xyz="-0.02375 0.043 0" rpy="-1.06616939423592 -1.5707963267949 0"/><geometry><capsule radius="0.05" length="0.0982458650529374"/></geometry></collision>
  </link>
  <link name="fr3_link5">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link5_visual1"><origin xyz="0 0 -0.153" rpy="0 0 0"/><geometry><capsule radius="0.045" length="0.19"/></geometry><material name="fr3_1"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision name="fr3_link5_collision1"><origin xyz="0 0 -0.153" rpy="0 0 0"/><geometry><capsule radius="0.045" length="0.19"/></geometry></collision>
  </link>
  <link name="fr3_link6">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link6_visual1"><origin xyz="0 0 0" rpy="3.14159265358979 0 3.14159265358979"/><geometry><cylinder radius="0.05" length="0.1"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link6_collision1"><origin xyz="0 0 0" rpy="3.14159265358979 0 3.14159265358979"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
    <visual name="fr3_link6_visual2"><origin xyz="0.044 0 0" rpy="0 1.5707963267949 0"/><geometry><capsule radius="0.04" length="0.088"/></geometry><material name="fr3_0"><color rgba="0.9 0.9 0.9 1"/></material></visual>
    <collision name="fr3_link6_collision2"><origin xyz="0.044 0 0" rpy="0 1.5707963267949 0"/><geometry><capsule radius="0.04" length="0.088"/></geometry></collision>
  </link>
  <link name="fr3_link7">
    <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual name="fr3_link7_visual1"><origin xyz="0 0 0.0524999999999999" rpy="3.14159265358979 0 3.14159265358979"/><geometry><cylinder radius="0.04" length="0.089"/></geometry><material name="fr3_1"><color rgba="0.25 0.25 0.28 1"/></material></visual>
    <collision name="fr3_link7_collision1"><origin xyz="0 0 0.0524999999999999" rpy="3.14159265358979 0 3.14159265358979"/><geometry><cylinder radius="0.04" length="0.089"/></geometry></collision>
  </link>
  <link name="fr3_link8">
    <inertial><mass value="0.5"/><origin xyz="0 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="fr3_joint1" type="revolute">
    <parent link="fr3_link0"/><child link="fr3_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7437" upper="2.7437" velocity="2.62" effort="87"/>
  </joint>
  <joint name="fr3_joint2" type="revolute">
    <parent link="fr3_link1"/><child link="fr3_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7837" upper="1.7837" velocity="2.62" effort="87"/>
  </joint>
  <joint name="fr3_joint3" type="revolute">
    <parent link="fr3_link2"/><child link="fr3_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9007" upper="2.9007" velocity="2.62" effort="87"/>
  </joint>
  <joint name="fr3_joint4" type="revolute">
    <parent link="fr3_link3"/><child link="fr3_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0421" upper="-0.1518" velocity="2.62" effort="87"/>
  </joint>
  <joint name="fr3_joint5" type="revolute">
    <parent link="fr3_link4"/><child link="fr3_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8065" upper="2.8065" velocity="5.26" effort="12"/>
  </joint>
  <joint name="fr3_joint6" type="revolute">
    <parent link="fr3_link5"/><child link="fr3_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.5445" upper="4.5169" velocity="4.18" effort="12"/>
  </joint>
  <joint name="fr3_joint7" type="revolute">
    <parent link="fr3_link6"/><child link="fr3_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0159" upper="3.0159" velocity="5.26" effort="12"/>
  </joint>
  <joint name="fr3_joint8" type="fixed">
    <parent link="fr3_link7"/><child link="fr3_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
</robot>
