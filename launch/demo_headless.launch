<!-- The demo calibration without a display: demo.launch rviz:=false plus the demo runner, which
     drives the four phases through the same services and topics as the panel and ends the launch
     when done (required). See atom_rviz_calibration/nodes/demo_runner.py. -->
<launch>
  <arg name="output" default="/tmp/atom_demo"/>
  <arg name="seed" default="0"/>
  <arg name="collections" default="30"/>             <!-- collections to take (at least 20; the 2D LiDAR needs ~30 for its bar) -->
  <arg name="config" default="$(find atom_rviz_calibration)/calibration/config.yml"/>

  <include file="$(find atom_rviz_calibration)/launch/demo.launch">
    <arg name="rviz" value="false"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="config" value="$(arg config)"/>
  </include>

  <node name="demo_runner" pkg="atom_rviz_calibration" type="run_demo" required="true" output="screen">
    <param name="config" value="$(arg config)"/>
    <param name="output" value="$(arg output)/results"/>
    <param name="dataset" value="$(arg output)/dataset"/>
    <param name="ground_truth" value="$(arg output)/ground_truth/ground_truth.json"/>
    <param name="collections" value="$(arg collections)"/>
  </node>
</launch>
