<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- a link and the revolute joint about z that carries it, x along its parent -->
  <xacro:macro name="revolute" params="name parent child x">
    <link name="${child}"/>
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/><child link="${child}"/>
      <origin xyz="${x} 0 0"/><axis xyz="0 0 1"/>
      <limit lower="${-radians(170)}" upper="${radians(170)}" effort="10" velocity="2"/>
    </joint>
  </xacro:macro>
</robot>
