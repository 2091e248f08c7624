<?xml version="1.0"?>
<package format="2">
  <name>arm_model</name>
  <version>0.1.0</version>
  <description>The 3-DOF teaching arm of "Aplicação de ROS como ferramenta de ensino a robótica" (UNIFOR), as braco's built-in robot.</description>
  <maintainer email="braco@example.org">braco</maintainer>
  <license>Apache-2.0</license>
</package>
