<!-- The demo calibration: the demo robot (nominal description + robot_state_publisher), the
     simulator (rendering from the true robot), set_initial_estimate, collect_data and RViz with
     the ATOM Calibration panel. `rviz:=false` starts the same without RViz.
     RViz is not required: closing it leaves the back end running (start RViz again with
     `rosrun atom_rviz_calibration rviz_session $(rospack find atom_rviz_calibration)/rviz/demo.rviz`).
     RViz gets a copy of the layout under $ROS_HOME/atom_rviz_calibration/ (File → Save writes
     there, never into the package); `fresh_layout:=true` copies the package's layout again.
     roslaunch starts a roscore when none is running. -->
<launch>
  <arg name="rviz" default="true"/>
  <arg name="output" default="/tmp/atom_demo"/>  <!-- everything the run writes -->
  <arg name="seed" default="0"/>                     <!-- simulator noise and true-robot seed -->
  <arg name="config" default="$(find atom_rviz_calibration)/calibration/config.yml"/>
  <arg name="fresh_layout" default="false"/>         <!-- true: overwrite the copy of the layout -->

  <include file="$(find atom_rviz_calibration)/launch/demo_backend.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="output" value="$(arg output)/dataset"/>
    <arg name="initial_estimate" value="$(arg output)/initial_estimate/demo_robot_initial_estimate.urdf"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="ground_truth_file" value="$(arg output)/ground_truth/ground_truth.json"/>
  </include>

  <group if="$(arg rviz)">
    <node unless="$(arg fresh_layout)" name="rviz" pkg="atom_rviz_calibration" type="rviz_session"
          args="$(find atom_rviz_calibration)/rviz/demo.rviz"/>
    <node if="$(arg fresh_layout)" name="rviz" pkg="atom_rviz_calibration" type="rviz_session"
          args="$(find atom_rviz_calibration)/rviz/demo.rviz --fresh"/>
  </group>
</launch>
