#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"

#include <QApplication>
#include <QClipboard>
#include <QFile>
#include <QFileInfo>
#include <QMessageBox>
#include <QSaveFile>
#include <QTimer>

#include <ros/console.h>

#include "atom_rviz_calibration/common/command_line.h"
#include "atom_rviz_calibration/common/results_marks.h"
#include "atom_rviz_calibration/tabs/calibration/argument_table.h"
#include "atom_rviz_calibration/tabs/calibration/results_rviz.h"
#include "atom_rviz_calibration/tabs/calibration/results_view.h"
#include "atom_rviz_calibration/tabs/calibration/run_control.h"
#include "ui_calibration_tab.h"

namespace atom_rviz_calibration
{
CalibrationTab::CalibrationTab(QWidget* parent)
  : QWidget(parent), ui_(std::make_unique<Ui::CalibrationTab>()), flags_client_(new FlagsClient(this))
{
  ui_->setupUi(this);
  table_ = new ArgumentTable(ui_->argsTable, this);
  run_ = new RunControl(ui_->outputEdit, ui_->runStatusLabel, this);
  results_ = new ResultsView({ ui_->resultTabs, ui_->chartsHost, ui_->resultsVerdictLabel, ui_->resultsSummaryLabel,
                               ui_->resultsTable, ui_->resultsIssuesList },
                             this);
  rviz_ = new ResultsInRviz({ ui_->liveViewCheck, ui_->resultsCollectionCombo, ui_->showCollectionButton, ui_->resultsRvizNote },
                            table_, this);
  results_file_ = temp_dir_.isValid() ? temp_dir_.filePath("results.json") : QString();

  QFont mono = ui_->outputEdit->font();
  mono.setFamily("Monospace");
  mono.setStyleHint(QFont::TypeWriter);
  mono.setPointSizeF(std::max(7.0, mono.pointSizeF() - 1));
  ui_->outputEdit->setFont(mono);
  ui_->commandEdit->setFont(mono);

  connect(ui_->calibrateButton, &QPushButton::clicked, this, &CalibrationTab::onCalibrateClicked);
  connect(ui_->stopButton, &QPushButton::clicked, run_, &RunControl::stop);
  connect(ui_->copyButton, &QPushButton::clicked, this, &CalibrationTab::onCopyClicked);
  connect(ui_->helpButton, &QPushButton::clicked, this, &CalibrationTab::onHelpClicked);
  connect(ui_->resultTabs, &QTabWidget::currentChanged, this, &CalibrationTab::settingsChanged);
  connect(table_, &ArgumentTable::changed, this, &CalibrationTab::onArgumentsChanged);
  connect(table_, &ArgumentTable::edited, this, &CalibrationTab::settingsChanged);  // the user's, not a pre-fill
  connect(run_, &RunControl::runningChanged, this, &CalibrationTab::updateButtons);
  connect(run_, &RunControl::startFailed, this, [this]() { results_->showNoResults("calibrate did not start."); });
  connect(run_, &RunControl::finished, this, &CalibrationTab::onRunFinished);
  connect(results_, &ResultsView::raiseIterations, this, [this](int iterations) {
    table_->setState("max_iterations", true, { QString::number(iterations) });
    run_->setStatus(QStringLiteral("-mi %1 set (Arguments → Solver): Calibrate runs with it.").arg(iterations));
    Q_EMIT settingsChanged();
  });
  connect(results_, &ResultsView::progressStatus, this, [this](const QString& text, bool error) {
    if (run_->running() || !run_->stopRequested())
      run_->setStatus(text, error);
  });

  table_->showPlaceholder("Reading calibrate's flags…");
  run_->setStatus("Reading calibrate's flags…");
  updateCommandLine();
  // Next turn of the event loop: whoever made this tab may still point flagsClient() elsewhere
  // (or defer it, see deferFlags()).
  QTimer::singleShot(0, this, [this]() {
    if (!defer_flags_)
      startFlags();
  });
}

CalibrationTab::~CalibrationTab() = default;

void CalibrationTab::initializeRos()
{
  results_->initializeRos();
}

void CalibrationTab::setCalibrateCommand(const QString& program, const QStringList& prefix_args)
{
  run_->setCommand(program, prefix_args);
  flags_client_->tool()->setCommand(program, prefix_args);
  updateCommandLine();
}

// ---------------------------------------------------------------- the flags

void CalibrationTab::startFlags()
{
  if (!flags_started_)
    refreshFlags();
}

void CalibrationTab::showEvent(QShowEvent* event)
{
  QWidget::showEvent(event);
  startFlags();  // deferred, but the user is here now
}

void CalibrationTab::refreshFlags()
{
  if (flags_client_->tool()->busy())
    return;
  flags_started_ = true;
  flags_done_ = false;
  flags_clock_.start();
  flags_client_->fetch([this](const FlagsReply& reply) { onFlags(reply); });
}

bool CalibrationTab::flagsReady() const
{
  return table_->ready();
}

void CalibrationTab::onFlags(const FlagsReply& reply)
{
  flags_done_ = true;
  ROS_INFO("ATOM Calibration panel: calibrate --describe-flags answered in %.1f s", flags_clock_.elapsed() / 1000.0);
  if (!reply.ok)
  {
    flags_error_ = reply.error;
    table_->showPlaceholder("No arguments: calibrate's flags could not be read (see the status line).");
    run_->setStatus(QStringLiteral("Could not read calibrate's flags, so nothing can be run: %1").arg(reply.error), true);
    updateCommandLine();
    return;
  }
  flags_error_.clear();
  table_->setFlags(reply.flags);
  rviz_->syncLiveView();
  if (reply.warnings.isEmpty())
    run_->setStatus("Idle.");
  else
    run_->setStatus(reply.warnings.join("; "), true);
  updateCommandLine();
}

QStringList CalibrationTab::arguments() const
{
  return table_->arguments(results_file_);
}

QString CalibrationTab::commandLine() const
{
  return commandLineForDisplay(run_->displayProgram(), run_->displayPrefix() + arguments(), table_->selectionFlags());
}

void CalibrationTab::onArgumentsChanged()
{
  rviz_->syncLiveView();
  updateCommandLine();
}

void CalibrationTab::updateCommandLine()
{
  const QString line = table_->ready() ? commandLine() : QString();
  if (ui_->commandEdit->toPlainText() != line)
    ui_->commandEdit->setPlainText(line);
  updateButtons();
}

void CalibrationTab::updateButtons()
{
  const bool run = run_->running();
  const QStringList missing = table_->ready() ? table_->missingRequired() : QStringList();
  const bool can_run = !run && table_->ready() && missing.isEmpty();
  ui_->calibrateButton->setEnabled(can_run);
  if (!table_->ready())
    ui_->calibrateButton->setToolTip(flags_error_.isEmpty() ? "Waiting for calibrate's flags" : flags_error_);
  else if (!missing.isEmpty())
    ui_->calibrateButton->setToolTip(QStringLiteral("Fill in %1 first").arg(missing.join(", ")));
  else if (!coverage_ok_)
    ui_->calibrateButton->setToolTip(
        QStringLiteral("The collections so far may not determine every sensor well: %1").arg(coverage_summary_));
  else
    ui_->calibrateButton->setToolTip("Run calibrate with these arguments");
  ui_->calibrateButton->setText(coverage_ok_ ? QStringLiteral("Calibrate") : QStringLiteral("Calibrate (coverage low)"));
  ui_->stopButton->setEnabled(run);
  ui_->argsTable->setEnabled(!run);
  ui_->copyButton->setEnabled(table_->ready());
  ui_->helpButton->setEnabled(table_->ready());
}

// ---------------------------------------------------------------- buttons

void CalibrationTab::onCopyClicked()
{
  QApplication::clipboard()->setText(commandLine());
  run_->setStatus("Command line copied to the clipboard.");
}

void CalibrationTab::onHelpClicked()
{
  QMessageBox box(QMessageBox::Information, "Calibrate arguments", table_->helpHtml(), QMessageBox::Ok, this);
  box.setTextFormat(Qt::RichText);
  box.exec();
}

void CalibrationTab::onCalibrateClicked()
{
  if (run_->running() || !table_->ready())
    return;
  const QStringList missing = table_->missingRequired();
  if (!missing.isEmpty())
  {
    run_->setStatus(QStringLiteral("Fill in %1 first.").arg(missing.join(", ")), true);
    return;
  }
  if (!results_file_.isEmpty())
    QFile::remove(results_file_);  // never show a previous run's results as this one's
  results_->reset();
  const Flag* ox = table_->flags().find(kOutputXacroDest);
  // calibrate writes -ox beside the target; only a converged run replaces the previous file.
  const QStringList args = ox ? output_.prepare(arguments(), ox->name) : arguments();
  run_dataset_ = table_->states().value(kDatasetDest).values.value(0);
  run_->start(args, commandLine());
  Q_EMIT settingsChanged();
}

void CalibrationTab::onRunFinished(int exit_code, double seconds)
{
  CalibrationResults r = results_->loadResults(results_file_);
  Verdict verdict = r.ok ? r.verdict
                         : (run_->stopRequested() || exit_code == 130) ? Verdict::Stopped
                         : exit_code == 0 ? Verdict::Converged
                                          : Verdict::Failed;
  if (run_->stopRequested() && verdict != Verdict::Stopped)
    verdict = Verdict::Stopped;  // stopped while writing: what it wrote is not what was asked for
  if (!r.ok)
    results_->showVerdict(verdict, QString());  // no results file: the exit code still tells
  const OutputGuard::Note note = output_.finish(verdict);
  if (!note.text.isEmpty())
  {
    results_->showOutputNote(note.text, note.warn);
    run_->setStatus(runStatusLabelText() + QStringLiteral(" ") + note.text, verdict != Verdict::Converged,
                    verdict == Verdict::ConvergedWithOutliers);
  }
  const bool kept = r.ok && keepResults(seconds);
  rviz_->afterRun(kept ? last_results_ : results_file_, r);
}

QString CalibrationTab::runStatusLabelText() const
{
  return ui_->runStatusLabel->text();
}

bool CalibrationTab::keepResults(double)
{
  // The results outlive RViz next to the dataset (the tab's own -rf file is temporary).
  QFile in(results_file_);
  if (run_dataset_.isEmpty() || !in.open(QIODevice::ReadOnly))
    return false;
  const QString kept = QFileInfo(run_dataset_).absoluteDir().filePath(kResultsName);
  QSaveFile out(kept);
  if (out.open(QIODevice::WriteOnly) && out.write(in.readAll()) >= 0 && out.commit())
  {
    last_results_ = kept;
    Q_EMIT settingsChanged();
    Q_EMIT resultsKept(kept);
    return true;
  }
  return false;
}

bool CalibrationTab::running() const
{
  return run_->running();
}

ProgressCharts* CalibrationTab::charts()
{
  return results_->charts();
}

// ---------------------------------------------------------------- other tabs

void CalibrationTab::setConfig(const ConfigSummary& summary)
{
  QStringList sensors;
  for (const SensorInfo& s : summary.sensors)
    sensors << s.name;
  table_->setSensors(sensors);
  table_->setDescription(summary.description_path);
  updateCommandLine();
}

void CalibrationTab::setDataset(const QStringList& collections, const QString& dataset_path, const QString& ground_truth)
{
  table_->setDataset(collections, dataset_path, ground_truth);
  rviz_->setCollections(collections);
  updateCommandLine();
}

void CalibrationTab::setSelectedCollection(const QString& collection)
{
  rviz_->setSelectedCollection(collection);
}

void CalibrationTab::setExcludedCollections(const QStringList& excluded)
{
  const QString dest = QStringLiteral("collection_selection_function");
  if (excluded.isEmpty())
    table_->setState(dest, false);
  else
    table_->setState(dest, true, { exclusionSelection(excluded) });
}

void CalibrationTab::setCoverage(bool sufficient, const QString& summary)
{
  coverage_ok_ = sufficient;
  coverage_summary_ = summary;
  updateButtons();
}

// ---------------------------------------------------------------- .rviz settings

void CalibrationTab::save(rviz::Config config) const
{
  table_->save(config.mapMakeChild("Arguments"));
  config.mapSetValue("Result Tab", ui_->resultTabs->currentIndex());
  if (!last_results_.isEmpty())
    config.mapSetValue("Results File", last_results_);
}

void CalibrationTab::load(const rviz::Config& config)
{
  const rviz::Config arguments = config.mapGetChild("Arguments");
  if (arguments.isValid())
    table_->load(arguments);
  QString results;
  if (config.mapGetString("Results File", &results) && !results.isEmpty() && QFileInfo(results).isFile())
  {
    last_results_ = results;
    rviz_->setResultsFile(results);
    QTimer::singleShot(0, this, [this, results]() { Q_EMIT resultsKept(results); });  // once the tabs are wired
    results_->loadResults(results);  // the last run's verdict and table, as they were
    results_->showOutputNote(QStringLiteral("Results of the last run, read from %1.").arg(results), false);
  }
  int tab = 0;
  if (config.mapGetInt("Result Tab", &tab))
    ui_->resultTabs->setCurrentIndex(tab);
}

}  // namespace atom_rviz_calibration
