<?xml version="1.0"?>
<!-- Test robot for `trajc info` and the default tool: several leaves (a camera on the base, two
     flange-like frames on the last link, a gripper jaw), a <mimic> on a fixed joint (as in
     Talos' fingertips), a continuous joint and a joint whose limits are all written as 0. -->
<robot name="tree_arm">
  <link name="base"/><link name="camera"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="ee_link"/><link name="tool0"/><link name="jaw"/><link name="fingertip"/>
  <joint name="camera_joint" type="fixed"><parent link="base"/><child link="camera"/>
    <origin xyz="0.1 0 0.5"/></joint>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit velocity="2" effort="50"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="0" upper="0" velocity="0" effort="0"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="3" effort="20"/></joint>
  <joint name="ee_fixed_joint" type="fixed"><parent link="l3"/><child link="ee_link"/>
    <origin xyz="0.2 0 0"/></joint>
  <joint name="tool0_joint" type="fixed"><parent link="l3"/><child link="tool0"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/></joint>
  <joint name="gripper_joint" type="prismatic"><parent link="l3"/><child link="jaw"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="10"/></joint>
  <joint name="fingertip_joint" type="fixed"><parent link="l3"/><child link="fingertip"/>
    <origin xyz="0.02 0 0"/><mimic joint="gripper_joint" multiplier="-1"/></joint>
</robot>
