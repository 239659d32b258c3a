#pragma once

#include <QObject>
#include <QString>
#include <QStringList>

#include "atom_rviz_calibration/tabs/calibration/results_model.h"

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;

namespace atom_rviz_calibration
{
class ArgumentTable;
class BackendLink;

/** @brief The widgets ResultsInRviz drives. */
struct RvizWidgets
{
  QCheckBox* live_view;    ///< beside Calibrate: calibrate -rv
  QComboBox* collection;   ///< the collection to show
  QPushButton* show;       ///< "Show before / after"
  QLabel* note;            ///< collect_data's answer
};

/**
 * @brief The result in RViz: the "Live view" switch (calibrate's -rv flag, offered only when
 * `calibrate --describe-flags` lists it) and, after a run, collect_data's
 * `/collect_data/show_collection` with the run's results file (the before / after view of one
 * collection: reprojected corners, residual-coloured LiDAR points, initial and calibrated frames).
 *
 * The call runs on a worker (BackendLink); its answer is shown under the buttons.
 */
class ResultsInRviz : public QObject
{
  Q_OBJECT
public:
  /** dest of calibrate's live-view flag (-rv). */
  static constexpr const char* kLiveViewDest = "ros_visualization";
  /** The service called after a run. */
  static constexpr const char* kShowService = "/collect_data/show_collection";

  ResultsInRviz(const RvizWidgets& widgets, ArgumentTable* table, QObject* parent = nullptr);
  ~ResultsInRviz() override;

  /** @brief The flags arrived (or changed state): show the switch when -rv is described; follow its state. */
  void syncLiveView();
  /** @brief The dataset's collections (the combo box offers them). */
  void setCollections(const QStringList& collections);
  /** @brief The collection selected in the Collect Data tab (shown after the next run). */
  void setSelectedCollection(const QString& collection);
  /**
   * @brief A run wrote @p results_file: show a used collection (the selected one unless calibrate
   * dropped it, else the first one it kept) with it.
   */
  void afterRun(const QString& results_file, const CalibrationResults& results);
  /** @brief Call show_collection for @p collection with @p results_file ("" : the saved data only). */
  void show(const QString& collection, const QString& results_file);
  /** @brief True while a call is in flight. */
  bool busy() const;
  /** @brief The results file the Show button passes (e.g. the last run's, read back at start). */
  void setResultsFile(const QString& results_file) { results_file_ = results_file; }
  /** @brief The results file the Show button passes. */
  QString resultsFile() const { return results_file_; }

Q_SIGNALS:
  /** @brief show_collection answered (@p ok: success) with @p message. */
  void shown(bool ok, const QString& message);

private:
  void setNote(const QString& text, const QString& colour);

  RvizWidgets w_;
  ArgumentTable* table_;
  BackendLink* link_;
  QString results_file_;
  QString selected_;
  QStringList collections_;
};

}  // namespace atom_rviz_calibration
