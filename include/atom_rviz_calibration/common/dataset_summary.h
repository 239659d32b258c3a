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
  /** A camera detection with fewer corners than the pattern has (calibrate's -rpd removes it). */
  bool partial = false;
  int expected_points = 0;  ///< the pattern's corner count for a camera (0 when unknown or not a camera)
  bool counted = true;      ///< num_points is known (a summary row from get_summary only names the state)
  bool no_data = false;     ///< the sensor has no data in this collection (summary state "no_data")

  /** @brief The sensor saw the pattern here (partly or fully). */
  bool seen() const { return detected && (!counted || num_points > 0); }
};

/** @brief One collection of the dataset. */
struct CollectionSummary
{
  QString name;  ///< zero-padded, e.g. "003"
  double stamp = 0.0;  ///< the collection's stamp (s; 0 when unknown)
  QVector<SensorLabelSummary> labels;
  /** Dataset sensors that did not detect the pattern here: calibrate drops the collection unless -uic. */
  QStringList missing;
  int sensor_count = 0;  ///< sensors of the dataset
  int detected_count = 0;

  /** @brief calibrate (without -uic) leaves it out: not every sensor detected the pattern. */
  bool dropped() const { return !missing.isEmpty(); }
  bool anyPartial() const;
};

/** @brief What the Collect Data tab shows of a dataset (parsed off the GUI thread). */
struct DatasetSummary
{
  bool ok = false;
  QString error;         ///< why parsing failed (when !ok)
  QString dataset_path;  ///< dataset.json path when the dataset names it (may be empty)
  QString ground_truth;  ///< a ground-truth file found beside the dataset ("" when none; see findGroundTruth)
  QStringList patterns;
  QStringList sensors;  ///< the dataset's sensors (its "sensors" section, else every labelled one)
  QVector<CollectionSummary> collections;  ///< sorted by name

  /** @brief The collection names, in order. */
  QStringList collectionNames() const;
};

/**
 * @brief Parse GetDataset's dataset_json (layout: docs/dataset.md) into a DatasetSummary.
 *
 * Collections are sorted by name; a label without `idxs` counts 0 points. The dataset path is
 * taken from `_metadata.dataset_file` (or `_metadata.path`) when present. A camera label is
 * partial when it has fewer points than `patterns.<p>.corners`; a collection misses the sensors
 * that did not detect the first pattern (the one calibrate uses by default).
 */
DatasetSummary summariseDataset(const QByteArray& dataset_json);

/**
 * @brief Parse GetSummary's rows_json (`[{"key", "stamp", "sensors": {s: "detected" | "partial" |
 * "not_detected" | "no_data"}, "complete"}]`) into collections (sorted by name). Point counts are
 * unknown (counted = false). @p sensor_order (the config's sensors) orders each collection's
 * labels; sensors it does not name follow in the row's order.
 * @return ok = false with the reason when rows_json is not a JSON list of objects
 */
DatasetSummary summariseRows(const QByteArray& rows_json, const QStringList& sensor_order = {});

/** @brief True when collection name @p a sorts before @p b (by length, then text: "999" < "1000"). */
bool collectionBefore(const QString& a, const QString& b);

/**
 * @brief A ground truth for @p dataset_path (dataset.json) as calibrate's -gt takes it: the
 * dataset folder's ground_truth.json or true.urdf, else those of a sibling ground_truth/ folder
 * (the demo's layout). Touches the file system: call it off the GUI thread.
 * @return the path, or "" when there is none
 */
QString findGroundTruth(const QString& dataset_path);

}  // namespace atom_rviz_calibration

Q_DECLARE_METATYPE(atom_rviz_calibration::DatasetSummary)
