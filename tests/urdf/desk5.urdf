<?xml version="1.0"?>
<!-- A small 5-DoF desktop arm of about 0.35 m reach (the layout of hobby and education arms:
     a base yaw, three pitch joints, a wrist roll), servo limits of ±150°, written for
     goalbabble's tests. -->
<robot name="desk5">
  <link name="base_link"/><link name="turntable"/><link name="upper"/><link name="fore"/>
  <link name="wrist"/><link name="hand"/><link name="tcp"/>
  <joint name="base_yaw" type="revolute"><parent link="base_link"/><child link="turntable"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-2.618" upper="2.618" effort="2" velocity="3"/></joint>
  <joint name="shoulder" type="revolute"><parent link="turntable"/><child link="upper"/>
    <origin xyz="0 0 0.04"/><axis xyz="0 1 0"/><limit lower="-1.571" upper="1.571" effort="2" velocity="3"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.12"/><axis xyz="0 1 0"/><limit lower="-2.618" upper="2.618" effort="2" velocity="3"/></joint>
  <joint name="wrist_pitch" type="revolute"><parent link="fore"/><child link="wrist"/>
    <origin xyz="0 0 0.11"/><axis xyz="0 1 0"/><limit lower="-1.745" upper="1.745" effort="1" velocity="3"/></joint>
  <joint name="wrist_roll" type="revolute"><parent link="wrist"/><child link="hand"/>
    <origin xyz="0 0 0.03"/><axis xyz="0 0 1"/><limit lower="-2.618" upper="2.618" effort="1" velocity="3"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="hand"/><child link="tcp"/><origin xyz="0.01 0 0.06"/></joint>
</robot>
