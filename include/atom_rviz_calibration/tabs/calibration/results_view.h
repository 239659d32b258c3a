#pragma once

#include <QObject>
#include <QString>

#ifndef Q_MOC_RUN
#include <atom_rviz_calibration/OptimizationProgress.h>
#include <ros/ros.h>
#endif

#include "atom_rviz_calibration/tabs/calibration/results_model.h"

class QLabel;
class QListWidget;
class QTableWidget;
class QTabWidget;
class QWidget;

namespace atom_rviz_calibration
{
class GuiCallbackQueue;
class ProgressCharts;

/** @brief The widgets of the Calibration tab's lower half that ResultsView fills. */
struct ResultsWidgets
{
  QTabWidget* tabs;      ///< pages progressPage, outputPage, resultsPage
  QWidget* charts_host;  ///< the live plots go here
  QLabel* verdict;       ///< the verdict, in its colour
  QLabel* summary;       ///< message, iterations, outputs
  QTableWidget* table;   ///< one row per sensor
  QListWidget* issues;   ///< rejected detections, outliers, dropped collections
};

/**
 * @brief The Calibration tab's lower half: live plots of /calibrate/progress, and the verdict,
 * per-sensor results and the detections / collections calibrate left out, from its results file.
 *
 * The verdict is shown as calibrate gives it: "converged" (green), "converged with outliers"
 * (amber, with the collections it names; exit code 3), "failed" (red), "stopped" (grey).
 */
class ResultsView : public QObject
{
  Q_OBJECT
public:
  explicit ResultsView(const ResultsWidgets& widgets, QObject* parent = nullptr);

  /** @brief Subscribe to /calibrate/progress (call once ROS is up). */
  void initializeRos();

  /** @brief A run starts: forget the previous one's points and results. */
  void reset();
  /** @brief Read and show @p results_file; the parsed results (ok = false when there are none). */
  CalibrationResults loadResults(const QString& results_file);
  /** @brief Show @p results. */
  void showResults(const CalibrationResults& results);
  /** @brief Show verdict @p v (with calibrate's @p status text when there is one). */
  void showVerdict(Verdict v, const QString& status);
  /** @brief "No results: …" in the summary (e.g. calibrate did not start). */
  void showNoResults(const QString& why);
  /** @brief Add a line about the calibrated description (@p warn: amber) under the summary. */
  void showOutputNote(const QString& text, bool warn);

  ProgressCharts* charts() const { return charts_; }

Q_SIGNALS:
  /** @brief A progress message arrived: a one-line status for the run status line. */
  void progressStatus(const QString& text, bool error);
  /** @brief The user asked (a link under a "did not converge" verdict) to set -mi to @p iterations. */
  void raiseIterations(int iterations);

private:
  void onProgress(const atom_rviz_calibration::OptimizationProgressConstPtr& msg);
  void fillTable(const CalibrationResults& r);
  void fillIssues(const CalibrationResults& r);

  ResultsWidgets w_;
  ProgressCharts* charts_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber progress_sub_;
  QString summary_html_;
  int last_iteration_ = -1;
  bool ros_ready_ = false;
};

/** @brief Colour (#rrggbb) the panel shows verdict @p v in. */
QString verdictColour(Verdict v);

}  // namespace atom_rviz_calibration
