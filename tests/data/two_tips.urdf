<?xml version="1.0"?>
<robot name="two_tips">
  <link name="base"/><link name="arm"/><link name="left"/><link name="right"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="jl" type="revolute"><parent link="arm"/><child link="left"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="jr" type="revolute"><parent link="arm"/><child link="right"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
