<?xml version="1.0"?>
<!-- A 6-joint arm for python -m bench (group ik_fr3): the layout of the common industrial
     arms with an offset wrist (a turning base, shoulder, elbow, three wrist joints, no two
     wrist axes meeting), its lengths made up (m); links as simple cylinders. -->
<robot name="six_joint">
  <link name="base"><collision><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.06" length="0.08"/></geometry></collision></link>
  <link name="shoulder"><collision><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision></link>
  <link name="upper_arm"><collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.32"/></geometry></collision></link>
  <link name="forearm"><collision><origin xyz="0 0 0.18"/><geometry><cylinder radius="0.035" length="0.3"/></geometry></collision></link>
  <link name="wrist_1"><collision><geometry><cylinder radius="0.03" length="0.06"/></geometry></collision></link>
  <link name="wrist_2"><collision><geometry><cylinder radius="0.03" length="0.06"/></geometry></collision></link>
  <link name="wrist_3"><collision><geometry><cylinder radius="0.03" length="0.03"/></geometry></collision></link>
  <joint name="base_turn" type="revolute"><parent link="base"/><child link="shoulder"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3.0" upper="3.0" effort="1" velocity="1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0.12 0" rpy="0 1.5708 0"/><axis xyz="0 1 0"/><limit lower="-3.0" upper="3.0" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 -0.1 0.4"/><axis xyz="0 1 0"/><limit lower="-2.8" upper="2.8" effort="1" velocity="1"/></joint>
  <joint name="wrist_1" type="revolute"><parent link="forearm"/><child link="wrist_1"/>
    <origin xyz="0 0 0.36" rpy="0 1.5708 0"/><axis xyz="0 1 0"/><limit lower="-3.0" upper="3.0" effort="1" velocity="1"/></joint>
  <joint name="wrist_2" type="revolute"><parent link="wrist_1"/><child link="wrist_2"/>
    <origin xyz="0 0.09 0"/><axis xyz="0 0 1"/><limit lower="-3.0" upper="3.0" effort="1" velocity="1"/></joint>
  <joint name="wrist_3" type="revolute"><parent link="wrist_2"/><child link="wrist_3"/>
    <origin xyz="0 0 0.09"/><axis xyz="0 1 0"/><limit lower="-3.0" upper="3.0" effort="1" velocity="1"/></joint>
</robot>
