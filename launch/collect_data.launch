<!-- Data collection: label every sensor and serve save/delete/get/set_auto_save.
     The atomic transforms (each sensor's parent_link -> child_link) come only from
     set_initial_estimate (e.g. set_initial_estimate.launch, running): nothing here publishes them,
     so without it a save is refused and names the missing transform. With bag_file, the bag's
     /tf_static (which holds the atomic joints too) is moved to /tf_static_from_bag;
     run_robot_state_publisher:=true then publishes every other joint of the description. -->
<launch>
  <arg name="config" default="$(find atom_rviz_calibration)/demo/calibration/config.yml"/>
  <arg name="output" default=""/>  <!-- dataset folder; "": $ROS_HOME/atom_dataset (~/.ros/atom_dataset) -->
  <arg name="bag_file" default=""/>
  <arg name="use_sim_time" default="$(eval bag_file != '')"/>
  <arg name="auto_save" default="false"/>
  <arg name="still_time" default="2.0"/>        <!-- auto save: seconds of a still scene before it saves -->
  <arg name="still_window" default="0.5"/>      <!-- s: a sensor is still when its detection stood still this long -->
  <arg name="still_px" default="1.0"/>          <!-- px: largest corner motion between frames that is still -->
  <arg name="still_m" default="0.01"/>          <!-- m: largest LiDAR board-centre motion between frames that is still -->
  <arg name="run_robot_state_publisher" default="false"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>

  <node if="$(eval bag_file != '')" pkg="rosbag" type="play" name="bag_player"
        args="--clock --loop $(arg bag_file)">
    <remap from="/tf_static" to="/tf_static_from_bag"/>
  </node>

  <group if="$(arg run_robot_state_publisher)">
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
      <param name="robot_description"
             command="rosrun atom_rviz_calibration set_initial_estimate --floating-description $(arg config)"/>
      <remap from="robot_description" to="robot_state_publisher/robot_description"/>
    </node>
  </group>

  <node pkg="atom_rviz_calibration" type="collect_data" name="collect_data" output="screen">
    <param name="config" value="$(arg config)"/>
    <param name="output" value="$(arg output)"/>
    <param name="auto_save" value="$(arg auto_save)"/>
    <param name="still_time" value="$(arg still_time)"/>
    <param name="still_window" value="$(arg still_window)"/>
    <param name="still_px" value="$(arg still_px)"/>
    <param name="still_m" value="$(arg still_m)"/>
  </node>
</launch>
