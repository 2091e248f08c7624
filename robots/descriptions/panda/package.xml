<?xml version="1.0"?>
<package format="2">
  <name>panda</name>
  <version>0.1.0</version>
  <description>braco built-in robot panda (see urdf/panda.urdf for the sources of every number).</description>
  <maintainer email="braco@example.org">braco</maintainer>
  <license>Apache-2.0</license>
</package>
