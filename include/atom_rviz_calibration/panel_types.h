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
};

/** @brief What the Configuration tab tells the other tabs when a config.yml has been loaded. */
struct ConfigSummary
{
  QString path;             ///< absolute path of config.yml
  QString package_name;     ///< ROS package it was found in (may be empty)
  QString anchored_sensor;  ///< empty when none
  QVector<SensorInfo> sensors;
  QStringList patterns;
};

/** @brief One sensor's label in one collection (for the Collect Data tree). */
struct SensorLabelSummary
{
  QString pattern;
  QString sensor;
  bool detected = false;
  int num_points = 0;  ///< len(idxs): image corners or LiDAR/depth points on the board
};

/** @brief One collection of the dataset. */
struct CollectionSummary
{
  QString name;  ///< zero-padded, e.g. "003"
  QVector<SensorLabelSummary> labels;
};

/** @brief What the Collect Data tab shows of a dataset (parsed off the GUI thread). */
struct DatasetSummary
{
  bool ok = false;
  QString error;         ///< why parsing failed (when !ok)
  QString dataset_path;  ///< dataset.json path when the dataset names it (may be empty)
  QStringList patterns;
  QVector<CollectionSummary> collections;  ///< sorted by name
};

/**
 * @brief Parse GetDataset's dataset_json (layout: docs/dataset.md) into a DatasetSummary.
 *
 * Collections are sorted by name; a label without `idxs` counts 0 points. The dataset path is
 * taken from `_metadata.dataset_file` (or `_metadata.path`) when present.
 */
DatasetSummary summariseDataset(const QByteArray& dataset_json);

}  // namespace atom_rviz_calibration

Q_DECLARE_METATYPE(atom_rviz_calibration::ConfigSummary)
Q_DECLARE_METATYPE(atom_rviz_calibration::DatasetSummary)
