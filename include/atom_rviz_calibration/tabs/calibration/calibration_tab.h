#pragma once

#include <QElapsedTimer>
#include <QTemporaryDir>
#include <QWidget>

#include <memory>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/common/flags_client.h"
#include "atom_rviz_calibration/common/panel_types.h"
#include "atom_rviz_calibration/tabs/calibration/output_guard.h"

namespace Ui
{
class CalibrationTab;
}

namespace atom_rviz_calibration
{
class ArgumentTable;
class ProgressCharts;
class ResultsInRviz;
class ResultsView;
class RunControl;

/**
 * @brief Calibration tab: the command line and the run (a child process, no shell) above four
 * pages: the calibrate arguments (a table built from `calibrate --describe-flags`), the live
 * progress plots, calibrate's output and the verdict with the per-sensor results.
 *
 * -ox is written through an OutputGuard (only a converged run replaces the previous file); the
 * results of each run are kept beside its dataset and shown again when RViz reopens the layout.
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
  /**
   * @brief Do not read the flags at start but when startFlags() is called or the tab is shown
   * (call before the first event-loop turn; the panel does, so RViz's start-up is not slowed).
   */
  void deferFlags() { defer_flags_ = true; }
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
  /** @brief Where the last run's results were kept (beside its dataset; "" when none). */
  QString lastResultsFile() const { return last_results_; }
  /** @brief Name of the kept results file in the dataset's folder. */
  static constexpr const char* kResultsName = "calibration_results.json";
  bool running() const;
  ProgressCharts* charts();
  /** @brief The live view switch and the before / after view in RViz. */
  ResultsInRviz* rviz() { return rviz_; }

public Q_SLOTS:
  /** @brief Read the flags unless they were read already. */
  void startFlags();
  void setConfig(const atom_rviz_calibration::ConfigSummary& summary);
  /** @brief The Collect Data tab's dataset: collection names, dataset.json path, a ground truth beside it. */
  void setDataset(const QStringList& collections, const QString& dataset_path, const QString& ground_truth = {});
  /** @brief The collection selected in the Collect Data tab: the one shown before / after the next run. */
  void setSelectedCollection(const QString& collection);
  /** @brief Collections the user left out in Collect Data: -csf becomes their exclusion (e.g. "!2-3,!7"). */
  void setExcludedCollections(const QStringList& excluded);
  /** @brief What collect_data's coverage says: when insufficient the Calibrate button says so (and why). */
  void setCoverage(bool sufficient, const QString& summary);

Q_SIGNALS:
  void settingsChanged();
  /** @brief A run's results (or the last run's, when a layout reopens) are kept at @p path. */
  void resultsKept(const QString& path);

private Q_SLOTS:
  void onCalibrateClicked();
  void onCopyClicked();
  void onHelpClicked();

protected:
  void showEvent(QShowEvent* event) override;

private:
  void onFlags(const FlagsReply& reply);
  void onArgumentsChanged();
  void onRunFinished(int exit_code, double seconds);
  /** @brief Copy the results beside the run's dataset; false when they could not be kept. */
  bool keepResults(double seconds);
  QString runStatusLabelText() const;
  void updateCommandLine();
  void updateButtons();

  std::unique_ptr<Ui::CalibrationTab> ui_;
  FlagsClient* flags_client_;
  ArgumentTable* table_;
  RunControl* run_;
  ResultsView* results_;
  ResultsInRviz* rviz_;
  QTemporaryDir temp_dir_;
  QString results_file_;
  QString last_results_;
  QString run_dataset_;
  OutputGuard output_;
  QString flags_error_;
  bool coverage_ok_ = true;
  QString coverage_summary_;
  bool flags_done_ = false;
  bool flags_started_ = false;
  bool defer_flags_ = false;
  QElapsedTimer flags_clock_;
};

}  // namespace atom_rviz_calibration
