<?xml version="1.0"?>
<package format="3">
  <name>gripper_arm_description</name>
  <version>0.1.0</version>
  <description>A 3-DOF arm with a two-finger gripper: braco's example of a ROS 2 style description
    (xacro with load_yaml and args, COLLADA/OBJ/STL meshes, ros2_control, a mimic finger).</description>
  <maintainer email="braco@example.org">braco</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <exec_depend>xacro</exec_depend>
  <export><build_type>ament_cmake</build_type></export>
</package>
