<?xml version="1.0" encoding="utf-8"?>
<!-- Test robot: a continuous wrist, a prismatic lift and a mimic finger; meshes that do not exist. -->
<robot name="gripper">
  <link name="world"/>
  <link name="column"><visual><geometry><mesh filename="package://nowhere/column.stl"/></geometry></visual></link>
  <link name="carriage"/>
  <link name="wrist"/>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <link name="tcp"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="column"/><origin xyz="0 0 0.1"/></joint>
  <joint name="lift" type="prismatic"><parent link="column"/><child link="carriage"/>
    <axis xyz="0 0 1"/><limit lower="0" upper="0.5" velocity="0.2" effort="100"/></joint>
  <joint name="spin" type="continuous"><parent link="carriage"/><child link="wrist"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit velocity="3" effort="5"/></joint>
  <joint name="finger_a_joint" type="prismatic"><parent link="wrist"/><child link="finger_a"/>
    <origin xyz="0 0.01 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="20"/></joint>
  <joint name="finger_b_joint" type="prismatic"><parent link="finger_a"/><child link="finger_b"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" velocity="0.1" effort="20"/>
    <mimic joint="finger_a_joint" multiplier="2" offset="0.001"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="finger_b"/><child link="tcp"/><origin xyz="0 0 0.05"/></joint>
</robot>
