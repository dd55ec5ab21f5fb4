<?xml version="1.0"?>
<robot name="rpr">
  <!-- a comment, <xacro:property name="x" value="${1}"/> -->
  <link name="b"/><link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l2"/><link name="l3"/><link name="t"/><link name="side"/>
  <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/><origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/><limit lower="0.1" upper="0.6" effort="1" velocity="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0 0.02 0.05" rpy="0.3 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="t"/><origin xyz="0.15 0 0.02" rpy="0 0 0"/></joint>
  <joint name="s" type="revolute"><parent link="l1"/><child link="side"/><axis xyz="1 0 0"/><limit lower="0" upper="0" effort="1" velocity="1"/><mimic joint="j1"/></joint>
</robot>
