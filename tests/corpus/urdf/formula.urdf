<?xml version="1.0"?>
<!-- The wall arm of tests/urdf/wall3.urdf with its first joint named as a spreadsheet formula:
     written to a CSV cell as text, never as a formula (tests/new_arm.rs). -->
<robot name="wall3">
  <link name="base"/>
  <joint name="=cmd|' /C calc'!A0" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0.05 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="upper"/>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <link name="fore"/>
  <joint name="wrist" type="revolute">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <link name="hand"/>
  <joint name="tip" type="fixed">
    <parent link="hand"/><child link="tool"/><origin xyz="0.15 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
