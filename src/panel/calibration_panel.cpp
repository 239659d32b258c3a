#include "atom_rviz_calibration/calibration_panel.h"

#include <pluginlib/class_list_macros.hpp>
#include <ros/console.h>

#include "ui_calibration_panel.h"

namespace atom_rviz_calibration
{
CalibrationPanel::CalibrationPanel(QWidget* parent) : rviz::Panel(parent), ui_(std::make_unique<Ui::CalibrationPanel>())
{
  ui_->setupUi(this);
}

CalibrationPanel::~CalibrationPanel() = default;

void CalibrationPanel::onInitialize()
{
  ROS_INFO("ATOM Calibration panel loaded");
}

void CalibrationPanel::load(const rviz::Config& config)
{
  rviz::Panel::load(config);
}

void CalibrationPanel::save(rviz::Config config) const
{
  rviz::Panel::save(config);
}

}  // namespace atom_rviz_calibration

PLUGINLIB_EXPORT_CLASS(atom_rviz_calibration::CalibrationPanel, rviz::Panel)
