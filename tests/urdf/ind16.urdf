<?xml version="1.0"?>
<!-- A 6-DoF industrial arm of about 1.6 m reach: tests/urdf/big6.urdf scaled by 0.55 (an offset
     shoulder, a long upper arm and forearm, a spherical wrist), written for goalbabble's tests. -->
<robot name="ind16">
  <link name="base_link"/><link name="link1"/><link name="link2"/><link name="link3"/>
  <link name="link4"/><link name="link5"/><link name="link6"/><link name="flange"/>
  <joint name="joint_1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.3713"/><axis xyz="0 0 1"/><limit lower="-3.2289" upper="3.2289" effort="1" velocity="1"/></joint>
  <joint name="joint_2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.1925 0 0"/><axis xyz="0 1 0"/><limit lower="-1.0472" upper="1.3963" effort="1" velocity="1"/></joint>
  <joint name="joint_3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.6325"/><axis xyz="0 1 0"/><limit lower="-2.4435" upper="1.3963" effort="1" velocity="1"/></joint>
  <joint name="joint_4" type="revolute"><parent link="link3"/><child link="link4"/>
    <origin xyz="0.671 0 -0.0226"/><axis xyz="1 0 0"/><limit lower="-6.1087" upper="6.1087" effort="1" velocity="1"/></joint>
  <joint name="joint_5" type="revolute"><parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2.0944" upper="2.0944" effort="1" velocity="1"/></joint>
  <joint name="joint_6" type="revolute"><parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-6.1087" upper="6.1087" effort="1" velocity="1"/></joint>
  <joint name="flange_joint" type="fixed"><parent link="link6"/><child link="flange"/><origin xyz="0.1183 0 0"/></joint>
</robot>
