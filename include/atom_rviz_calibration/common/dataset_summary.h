#pragma once

#include <QByteArray>
#include <QMetaType>
#include <QString>
#include <QStringList>
#include <QVector>

namespace atom_rviz_calibration
{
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

  /** @brief The collection names, in order. */
  QStringList collectionNames() const;
};

/**
 * @brief Parse GetDataset's dataset_json (layout: docs/dataset.md) into a DatasetSummary.
 *
 * Collections are sorted by name; a label without `idxs` counts 0 points. The dataset path is
 * taken from `_metadata.dataset_file` (or `_metadata.path`) when present.
 */
DatasetSummary summariseDataset(const QByteArray& dataset_json);

}  // namespace atom_rviz_calibration

Q_DECLARE_METATYPE(atom_rviz_calibration::DatasetSummary)
