<?xml version="1.0"?>
<package format="2">
  <name>adhuc_ros</name>
  <version>0.1.0</version>
  <description>The AdHuC activity recognition engine as a ROS 1 node (adhuc_node) and its launch files: each person's id, state, box, 3D centre and activity per frame from a depth camera (docs/ros.md).</description>
  <maintainer email="adhuc@example.org">AdHuC engine</maintainer>
  <license>BSD</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>message_filters</depend>
  <depend>adhuc_msgs</depend>
</package>
