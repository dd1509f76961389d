<?xml version="1.0"?>
<package format="2">
  <name>adhuc_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the AdHuC activity recognition engine: each person's id, state, box, 3D centre and activity per frame.</description>
  <maintainer email="adhuc@example.org">AdHuC engine</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
</package>
