<!-- The demo calibration: the demo robot (nominal description + robot_state_publisher), the
     simulator (rendering from the true robot), set_initial_estimate, collect_data and RViz with
     the ATOM Calibration panel. `rviz:=false` starts the same without RViz.
     roslaunch starts a roscore when none is running. -->
<launch>
  <arg name="rviz" default="true"/>
  <arg name="output" default="/tmp/atom_demo"/>  <!-- everything the run writes -->
  <arg name="seed" default="0"/>                     <!-- simulator noise and true-robot seed -->
  <arg name="config" default="$(find atom_rviz_calibration)/calibration/config.yml"/>

  <include file="$(find atom_rviz_calibration)/launch/demo_backend.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="output" value="$(arg output)/dataset"/>
    <arg name="initial_estimate" value="$(arg output)/initial_estimate/demo_robot_initial_estimate.urdf"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="ground_truth_file" value="$(arg output)/ground_truth/ground_truth.json"/>
  </include>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" required="true"
        args="-d $(find atom_rviz_calibration)/rviz/demo.rviz"/>
</launch>
