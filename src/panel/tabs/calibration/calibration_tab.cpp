#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"

#include <QApplication>
#include <QClipboard>
#include <QFile>
#include <QMessageBox>
#include <QTimer>

#include "atom_rviz_calibration/common/command_line.h"
#include "atom_rviz_calibration/tabs/calibration/argument_table.h"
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
  results_ = new ResultsView(ui_->resultTabs, ui_->chartsHost, ui_->resultsTable, ui_->resultsSummaryLabel, this);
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
  connect(run_, &RunControl::runningChanged, this, &CalibrationTab::updateButtons);
  connect(run_, &RunControl::startFailed, this, [this]() { results_->showNoResults("calibrate did not start."); });
  connect(run_, &RunControl::finished, this, [this]() { results_->loadResults(results_file_); });
  connect(results_, &ResultsView::progressStatus, this, [this](const QString& text, bool error) {
    if (run_->running() || !run_->stopRequested())
      run_->setStatus(text, error);
  });

  table_->showPlaceholder("Reading calibrate's flags…");
  run_->setStatus("Reading calibrate's flags…");
  updateCommandLine();
  // Next turn of the event loop: whoever made this tab may still point flagsClient() elsewhere.
  QTimer::singleShot(0, this, &CalibrationTab::refreshFlags);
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

void CalibrationTab::refreshFlags()
{
  if (flags_client_->tool()->busy())
    return;
  flags_done_ = false;
  flags_client_->fetch([this](const FlagsReply& reply) { onFlags(reply); });
}

bool CalibrationTab::flagsReady() const
{
  return table_->ready();
}

void CalibrationTab::onFlags(const FlagsReply& reply)
{
  flags_done_ = true;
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
  updateCommandLine();
  Q_EMIT settingsChanged();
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
  else
    ui_->calibrateButton->setToolTip("Run calibrate with these arguments");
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
  run_->start(arguments(), commandLine());
  Q_EMIT settingsChanged();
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
  updateCommandLine();
}

void CalibrationTab::setDataset(const QStringList& collections, const QString& dataset_path)
{
  table_->setDataset(collections, dataset_path);
  updateCommandLine();
}

// ---------------------------------------------------------------- .rviz settings

void CalibrationTab::save(rviz::Config config) const
{
  table_->save(config.mapMakeChild("Arguments"));
  config.mapSetValue("Result Tab", ui_->resultTabs->currentIndex());
}

void CalibrationTab::load(const rviz::Config& config)
{
  const rviz::Config arguments = config.mapGetChild("Arguments");
  if (arguments.isValid())
    table_->load(arguments);
  int tab = 0;
  if (config.mapGetInt("Result Tab", &tab))
    ui_->resultTabs->setCurrentIndex(tab);
}

}  // namespace atom_rviz_calibration
