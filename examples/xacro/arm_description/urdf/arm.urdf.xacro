<?xml version="1.0"?>
<!-- A planar 2R arm: tip x = L1 cos q1 + L2 cos(q1 + q2), y = L1 sin q1 + L2 sin(q1 + q2).
     L1 is an argument (default 0.5), L2 comes from config/arm.yaml (0.3). -->
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="L1" default="0.5"/>
  <xacro:arg name="prefix" default=""/>
  <xacro:include filename="$(find arm_description)/urdf/macros.xacro"/>
  <xacro:property name="config" value="${xacro.load_yaml('$(find arm_description)/config/arm.yaml')}"/>
  <xacro:property name="p" value="$(arg prefix)"/>

  <link name="${p}base"/>
  <xacro:revolute name="${p}shoulder" parent="${p}base" child="${p}upper" x="0"/>
  <xacro:revolute name="${p}elbow" parent="${p}upper" child="${p}fore" x="$(arg L1)"/>
  <link name="${p}tool"/>
  <joint name="${p}tool_joint" type="fixed">
    <parent link="${p}fore"/><child link="${p}tool"/>
    <origin xyz="${config['L2']} 0 0"/>
  </joint>
</robot>
