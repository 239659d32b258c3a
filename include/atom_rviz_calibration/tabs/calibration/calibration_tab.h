#pragma once

#include <QTemporaryDir>
#include <QWidget>

#include <memory>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/common/flags_client.h"
#include "atom_rviz_calibration/common/panel_types.h"

namespace Ui
{
class CalibrationTab;
}

namespace atom_rviz_calibration
{
class ArgumentTable;
class ProgressCharts;
class ResultsView;
class RunControl;

/**
 * @brief Calibration tab: the command line and the run (a child process, no shell) above four
 * pages: the calibrate arguments (a table built from `calibrate --describe-flags`), the live
 * progress plots, calibrate's output and the per-sensor results.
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
   * @brief Run and show @p program with @p prefix_args before the calibrate arguments (tests
   * use a fake). By default the tab runs what `rosrun atom_rviz_calibration calibrate` runs and
   * shows the rosrun form.
   */
  void setCalibrateCommand(const QString& program, const QStringList& prefix_args);

  /** @brief Read the flags again from `<program> --describe-flags` (what the tab does at start). */
  void refreshFlags();
  /** @brief The flags client (tests point it at a fake before the first event-loop turn). */
  FlagsClient* flagsClient() { return flags_client_; }
  /** @brief True once the flags arrived and the table is built. */
  bool flagsReady() const;
  /** @brief True once the flag request ended (successfully or not). */
  bool flagsDone() const { return flags_done_; }

  ArgumentTable* argumentTable() { return table_; }
  /** @brief The argument list the Calibrate button would run (after the program and prefix). */
  QStringList arguments() const;
  /** @brief The command line as displayed (quoted for a shell). */
  QString commandLine() const;
  /** @brief The results file this tab passes (-rf) and reads. */
  QString resultsFile() const { return results_file_; }
  bool running() const;
  ProgressCharts* charts();

public Q_SLOTS:
  void setConfig(const atom_rviz_calibration::ConfigSummary& summary);
  /** @brief The Collect Data tab's dataset: collection names and dataset.json path. */
  void setDataset(const QStringList& collections, const QString& dataset_path);

Q_SIGNALS:
  void settingsChanged();

private Q_SLOTS:
  void onCalibrateClicked();
  void onCopyClicked();
  void onHelpClicked();

private:
  void onFlags(const FlagsReply& reply);
  void onArgumentsChanged();
  void updateCommandLine();
  void updateButtons();

  std::unique_ptr<Ui::CalibrationTab> ui_;
  FlagsClient* flags_client_;
  ArgumentTable* table_;
  RunControl* run_;
  ResultsView* results_;
  QTemporaryDir temp_dir_;
  QString results_file_;
  QString flags_error_;
  bool flags_done_ = false;
};

}  // namespace atom_rviz_calibration
