<!-- Two cameras, one node each in its own namespace, on one master (docs/ros.md):
     roslaunch adhuc_ros two_cameras.launch [camera1:=camera1 camera2:=camera2]
     On two machines, start one_camera.launch on each with ROS_MASTER_URI
     pointing at the one master and ROS_IP set to each machine's address. -->
<launch>
  <arg name="camera1" default="camera1"/>
  <arg name="camera2" default="camera2"/>
  <arg name="device" default="auto"/>
  <!-- Two nodes share the machine's cores: one worker thread each. -->
  <arg name="threads" default="1"/>
  <include file="$(find adhuc_ros)/launch/one_camera.launch">
    <arg name="camera" value="$(arg camera1)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="threads" value="$(arg threads)"/>
  </include>
  <include file="$(find adhuc_ros)/launch/one_camera.launch">
    <arg name="camera" value="$(arg camera2)"/>
    <arg name="device" value="$(arg device)"/>
    <arg name="threads" value="$(arg threads)"/>
  </include>
</launch>
