<!-- Data collection: label every sensor and serve save/delete/get.
     The atomic transforms come from TF: from the bag, from your robot_state_publisher, or from
     set_initial_estimate (run_robot_state_publisher:=true publishes the nominal description). -->
<launch>
  <arg name="config" default="$(find atom_rviz_calibration)/demo/calibration/config.yml"/>
  <arg name="output" default=""/>  <!-- dataset folder; "": $ROS_HOME/atom_dataset (~/.ros/atom_dataset) -->
  <arg name="bag_file" default=""/>
  <arg name="use_sim_time" default="$(eval bag_file != '')"/>
  <arg name="auto_save" default="false"/>
  <arg name="still_time" default="2.0"/>        <!-- seconds of a still scene before an auto save -->
  <arg name="run_robot_state_publisher" default="false"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>

  <node if="$(eval bag_file != '')" pkg="rosbag" type="play" name="bag_player"
        args="--clock --loop $(arg bag_file)"/>

  <group if="$(arg run_robot_state_publisher)">
    <param name="robot_description"
           command="rosrun atom_rviz_calibration set_initial_estimate --description $(arg config)"/>
    <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  </group>

  <node pkg="atom_rviz_calibration" type="collect_data" name="collect_data" output="screen">
    <param name="config" value="$(arg config)"/>
    <param name="output" value="$(arg output)"/>
    <param name="auto_save" value="$(arg auto_save)"/>
    <param name="still_time" value="$(arg still_time)"/>
  </node>
</launch>
