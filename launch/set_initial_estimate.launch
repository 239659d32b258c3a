<!-- Initial estimate: interactive markers for every non-anchored sensor.
     robot_state_publisher gets the description with the atomic joints made `floating`, because
     set_initial_estimate broadcasts those joints on /tf itself (two publishers of one transform
     would fight). Set run_robot_state_publisher:=false if your bringup already runs one; it must
     then not publish the atomic joints either. -->
<launch>
  <arg name="config" default="$(find atom_rviz_calibration)/demo/calibration/config.yml"/>
  <arg name="output" default=""/>               <!-- "" : next to the description, <name>_initial_estimate.urdf[.xacro] -->
  <arg name="bag_file" default=""/>             <!-- optional: played with rosbag play -(-)clock -(-)loop -->
  <arg name="use_sim_time" default="$(eval bag_file != '')"/>
  <arg name="marker_scale" default="0.3"/>
  <arg name="rate" default="20"/>
  <arg name="run_robot_state_publisher" default="true"/>
  <arg name="set_robot_description" default="true"/>  <!-- the nominal description, for RViz -->

  <param name="use_sim_time" value="$(arg use_sim_time)"/>
  <param if="$(arg set_robot_description)" name="robot_description"
         command="rosrun atom_rviz_calibration set_initial_estimate --description $(arg config)"/>

  <!-- The bag's /tf_static would contain the atomic joints too (fighting this node's /tf), so it is
       moved aside; robot_state_publisher below publishes every other fixed joint. -->
  <node if="$(eval bag_file != '')" pkg="rosbag" type="play" name="bag_player"
        args="--clock --loop $(arg bag_file)">
    <remap from="/tf_static" to="/tf_static_from_bag"/>
  </node>

  <node if="$(arg run_robot_state_publisher)" pkg="robot_state_publisher" type="robot_state_publisher"
        name="robot_state_publisher">
    <!-- it looks robot_description up from its namespace, where the nominal one is: the remap
         points it at this private, floating copy -->
    <param name="robot_description"
           command="rosrun atom_rviz_calibration set_initial_estimate --floating-description $(arg config)"/>
    <remap from="robot_description" to="robot_state_publisher/robot_description"/>
  </node>

  <node pkg="atom_rviz_calibration" type="set_initial_estimate" name="set_initial_estimate" output="screen">
    <param name="config" value="$(arg config)"/>
    <param name="output" value="$(arg output)"/>
    <param name="marker_scale" value="$(arg marker_scale)"/>
    <param name="rate" value="$(arg rate)"/>
  </node>
</launch>
