<?xml version="1.0"?>
<!-- A 4-DoF SCARA (tests/new_arm.rs, docs/results.md "New arms from their URDF"): a continuous base joint, a
     revolute elbow, a prismatic quill and a continuous wrist; links 0.35 and 0.3 m, the quill
     0.2 m. -->
<robot name="scara4">
  <link name="base"/>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
  </joint>
  <link name="l1"/>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.35 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>
  </joint>
  <link name="l2"/>
  <joint name="j3" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <link name="l3"/>
  <joint name="j4" type="continuous">
    <parent link="l3"/><child link="tool"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="tool"/>
</robot>
