#pragma once

#include <QMetaType>
#include <QString>
#include <QStringList>
#include <QVector>

namespace atom_rviz_calibration
{
/** @brief One sensor of the loaded config, as the tabs need it. */
struct SensorInfo
{
  QString name;
  QString modality;     ///< rgb | lidar3d | lidar2d | depth (may be empty when unknown)
  QString link;         ///< frame of the sensor's data (header.frame_id)
  QString parent_link;  ///< parent of the atomic transform (frame of the initial-estimate marker)
  QString child_link;   ///< child of the atomic transform

  bool isLidar() const { return modality == "lidar3d" || modality == "lidar2d"; }
  /** @brief Labelled from a seed point (data_labeler's seed markers): LiDARs and depth cameras. */
  bool isSeeded() const { return isLidar() || modality == "depth"; }
};

/** @brief What the Configuration tab tells the other tabs when a config.yml has been loaded. */
struct ConfigSummary
{
  QString path;             ///< absolute path of config.yml
  QString package_name;     ///< ROS package it was found in (may be empty)
  QString anchored_sensor;  ///< empty when none
  QString description_path;  ///< the robot description, resolved (may be empty)
  QVector<SensorInfo> sensors;
  QStringList patterns;
};

}  // namespace atom_rviz_calibration

Q_DECLARE_METATYPE(atom_rviz_calibration::ConfigSummary)
