<library path="lib/libatom_rviz_calibration_panel">
  <class name="atom_rviz_calibration/CalibrationPanel"
         type="atom_rviz_calibration::CalibrationPanel"
         base_class_type="rviz::Panel">
    <description>ATOM Calibration: configure, place sensors, collect data and calibrate every sensor of the robot.</description>
  </class>
</library>
