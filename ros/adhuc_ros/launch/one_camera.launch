<!-- The engine on one Kinect-class camera, as openni2_launch publishes it
     (docs/ros.md): roslaunch adhuc_ros one_camera.launch [camera:=camera]
     Results: /$(arg camera)/adhuc_node/people (adhuc_msgs/People),
     .../markers (rviz) and .../image (annotated). -->
<launch>
  <arg name="camera" default="camera"/>
  <!-- openni2_launch: depth_registered with depth_registration:=true, so that
       color and depth share one image grid, as the engine expects. -->
  <arg name="depth_topic" default="depth_registered/image_raw"/>
  <arg name="color_topic" default="rgb/image_raw"/>
  <arg name="camera_info_topic" default="depth_registered/camera_info"/>
  <arg name="model" default=""/>
  <arg name="device" default="auto"/>
  <arg name="threads" default="2"/>
  <arg name="queue_size" default="2"/>
  <group ns="$(arg camera)">
    <node pkg="adhuc_ros" type="adhuc_node" name="adhuc_node" output="screen" required="true">
      <param name="depth_topic" value="$(arg depth_topic)"/>
      <param name="color_topic" value="$(arg color_topic)"/>
      <param name="camera_info_topic" value="$(arg camera_info_topic)"/>
      <param name="model" value="$(arg model)" if="$(eval model != '')"/>
      <param name="device" value="$(arg device)"/>
      <param name="threads" value="$(arg threads)"/>
      <param name="queue_size" value="$(arg queue_size)"/>
    </node>
  </group>
</launch>
