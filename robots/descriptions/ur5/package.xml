<?xml version="1.0"?>
<package format="2">
  <name>ur5</name>
  <version>0.1.0</version>
  <description>braco built-in robot ur5 (see urdf/ur5.urdf for the sources of every number).</description>
  <maintainer email="braco@example.org">braco</maintainer>
  <license>Apache-2.0</license>
</package>
