#pragma once

#include <QElapsedTimer>
#include <QMap>
#include <QPointer>
#include <QProcess>
#include <QTemporaryDir>
#include <QWidget>

#include <memory>

#ifndef Q_MOC_RUN
#include <atom_rviz_calibration/OptimizationProgress.h>
#include <ros/ros.h>
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/backend_link.h"
#include "atom_rviz_calibration/calibrate_command.h"
#include "atom_rviz_calibration/panel_types.h"

class QAction;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QMenu;
class QSpinBox;
class QTableWidgetItem;
class QToolButton;

namespace Ui
{
class CalibrationTab;
}

namespace atom_rviz_calibration
{
class ProgressCharts;

/**
 * @brief Calibration tab: build the calibrate command from a table of arguments, run it as a
 * child process (no shell), plot its live progress and show the per-sensor results.
 */
class CalibrationTab : public QWidget
{
  Q_OBJECT
public:
  explicit CalibrationTab(QWidget* parent = nullptr);
  ~CalibrationTab() override;

  /** @brief Subscribe to /calibrate/progress (call once ROS is up). */
  void initializeRos();

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  /**
   * @brief Run @p program with @p prefix_args before the calibrate arguments (tests use a fake).
   *
   * By default the tab runs `<prefix>/lib/atom_rviz_calibration/calibrate` (what
   * `rosrun atom_rviz_calibration calibrate` runs; rosrun itself when it is not found) and shows
   * the rosrun form.
   */
  void setCalibrateCommand(const QString& program, const QStringList& prefix_args);

  /** @brief The table's current values. */
  CalibrateOptions options() const;
  /** @brief Put @p o into the table (what load() does). */
  void setOptions(const CalibrateOptions& o);
  /** @brief The argument list the Calibrate button would run (after the program and prefix). */
  QStringList arguments() const;
  /** @brief The command line as displayed (quoted for a shell). */
  QString commandLine() const;
  /** @brief The -rf results file this tab passes and reads. */
  QString resultsFile() const { return results_file_; }
  bool running() const { return process_ != nullptr; }
  ProgressCharts* charts() { return charts_; }

public Q_SLOTS:
  void setConfig(const atom_rviz_calibration::ConfigSummary& summary);
  /** @brief The Collect Data tab's dataset: collection names (for -csf) and dataset.json path. */
  void setDataset(const QStringList& collections, const QString& dataset_path);

Q_SIGNALS:
  void settingsChanged();

private Q_SLOTS:
  void onCalibrateClicked();
  void onStopClicked();
  void onCopyClicked();
  void onHelpClicked();
  void onArgumentsEdited();

private:
  void buildTable();
  int addRow(const QString& flag, const QString& label, QWidget* editor, bool checkable = true);
  QTableWidgetItem* rowItem(const QString& flag) const;
  bool isChecked(const QString& flag) const;
  void setChecked(const QString& flag, bool on);
  void rebuildSensorMenu(const QStringList& sensors, const QStringList& checked);
  QStringList checkedSensors() const;
  void updateCommandLine();
  void onProcessOutput();
  void onProcessFinished(int exit_code, QProcess::ExitStatus status);
  void onProgress(const atom_rviz_calibration::OptimizationProgressConstPtr& msg);
  void loadResults();
  void setRunStatus(const QString& text, bool error = false);
  void updateButtons();

  std::unique_ptr<Ui::CalibrationTab> ui_;
  ProgressCharts* charts_;
  QMap<QString, int> row_of_flag_;
  // editors
  QLineEdit* json_edit_ = nullptr;
  QSpinBox* sr_spin_ = nullptr;
  QSpinBox* ss_spin_ = nullptr;
  QDoubleSpinBox* nig_t_spin_ = nullptr;
  QDoubleSpinBox* nig_r_spin_ = nullptr;
  QToolButton* ssf_button_ = nullptr;
  QMenu* ssf_menu_ = nullptr;
  QSpinBox* csf_min_spin_ = nullptr;
  QSpinBox* csf_max_spin_ = nullptr;
  QLineEdit* ox_edit_ = nullptr;
  QLineEdit* oj_edit_ = nullptr;
  QComboBox* loss_combo_ = nullptr;

  QString program_;  // shown in the command line
  QStringList prefix_args_;
  bool custom_command_ = false;  // setCalibrateCommand() was used: run exactly what is shown
  QTemporaryDir temp_dir_;
  QString results_file_;
  QString auto_json_;  // the -json value we filled in ourselves (replaced when the dataset moves)
  QPointer<QProcess> process_;
  bool stop_requested_ = false;
  QElapsedTimer run_clock_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber progress_sub_;
  int last_iteration_ = -1;
  bool ros_ready_ = false;
  bool loading_ = false;
};

}  // namespace atom_rviz_calibration
