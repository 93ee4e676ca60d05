<?xml version="1.0"?>
<package format="3">
  <name>arm_description</name>
  <version>0.1.0</version>
  <description>A planar two-link arm, laid out as a ROS description package (jaccli's xacro example).</description>
  <maintainer email="jaccli@example.org">jaccli</maintainer>
  <license>MIT</license>
</package>
