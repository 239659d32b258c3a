#pragma once

#include <QObject>
#include <QString>

#ifndef Q_MOC_RUN
#include <atom_rviz_calibration/OptimizationProgress.h>
#include <ros/ros.h>
#endif

class QLabel;
class QTableWidget;
class QTabWidget;
class QWidget;

namespace atom_rviz_calibration
{
class GuiCallbackQueue;
class ProgressCharts;

/**
 * @brief The Calibration tab's lower half: live plots of /calibrate/progress, and the
 * per-sensor results table and summary read from calibrate's results file.
 */
class ResultsView : public QObject
{
  Q_OBJECT
public:
  /** The widgets it fills: the result tabs (progressPage, outputPage, resultsPage), the charts' host, the table and summary. */
  ResultsView(QTabWidget* tabs, QWidget* charts_host, QTableWidget* table, QLabel* summary, QObject* parent = nullptr);

  /** @brief Subscribe to /calibrate/progress (call once ROS is up). */
  void initializeRos();

  /** @brief A run starts: forget the previous one's points and results. */
  void reset();
  /** @brief Show the results of @p results_file (or why there are none). */
  void loadResults(const QString& results_file);
  /** @brief "No results: …" in the summary (e.g. calibrate did not start). */
  void showNoResults(const QString& why);

  ProgressCharts* charts() const { return charts_; }

Q_SIGNALS:
  /** @brief A progress message arrived: a one-line status for the run status line. */
  void progressStatus(const QString& text, bool error);

private:
  void onProgress(const atom_rviz_calibration::OptimizationProgressConstPtr& msg);

  QTabWidget* tabs_;
  QTableWidget* table_;
  QLabel* summary_;
  ProgressCharts* charts_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber progress_sub_;
  int last_iteration_ = -1;
  bool ros_ready_ = false;
};

}  // namespace atom_rviz_calibration
