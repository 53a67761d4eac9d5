<?xml version="1.0"?>
<robot name="test">
  <link name="base"/><link name="torso"/><link name="upper"/><link name="fore"/><link name="slider"/><link name="tip"/>
  <link name="camera"/>
  <joint name="mount" type="fixed"><parent link="base"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
  <joint name="shoulder" type="revolute"><parent link="torso"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="fore"/><child link="slider"/><origin xyz="0.4 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="tipj" type="fixed"><parent link="slider"/><child link="tip"/><origin xyz="0.05 0 0"/></joint>
  <joint name="cam" type="fixed"><parent link="torso"/><child link="camera"/><origin xyz="0 0 0.3"/></joint>
</robot>

