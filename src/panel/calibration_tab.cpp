#include "atom_rviz_calibration/calibration_tab.h"

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QMessageBox>
#include <QScrollBar>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>

#include "atom_rviz_calibration/config_tool_client.h"
#include "atom_rviz_calibration/progress_charts.h"
#include "ui_calibration_tab.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr int kKillAfterMs = 3000;

QWidget* row(std::initializer_list<QWidget*> widgets, QWidget* stretch_widget = nullptr)
{
  auto* w = new QWidget;
  auto* lay = new QHBoxLayout(w);
  lay->setContentsMargins(2, 0, 2, 0);
  lay->setSpacing(4);
  for (QWidget* x : widgets)
    lay->addWidget(x, x == stretch_widget ? 1 : 0);
  if (!stretch_widget)
    lay->addStretch(1);
  return w;
}

QLabel* small(const QString& text)
{
  auto* l = new QLabel(text);
  return l;
}

QString formatRms(double rms, const QString& units)
{
  if (units == "m")
    return QStringLiteral("%1 mm").arg(rms * 1000.0, 0, 'f', 2);
  return QStringLiteral("%1 %2").arg(rms, 0, 'f', 3).arg(units.isEmpty() ? "" : units);
}

QString pair(const QJsonValue& a, const QJsonValue& b, int da, int db)
{
  if (a.isNull() || a.isUndefined() || b.isNull() || b.isUndefined())
    return QStringLiteral("–");
  return QStringLiteral("%1 / %2").arg(a.toDouble(), 0, 'f', da).arg(b.toDouble(), 0, 'f', db);
}
}  // namespace

CalibrationTab::CalibrationTab(QWidget* parent)
  : QWidget(parent)
  , ui_(std::make_unique<Ui::CalibrationTab>())
  , program_("rosrun")
  , prefix_args_{ "atom_rviz_calibration", "calibrate" }
{
  ui_->setupUi(this);
  charts_ = new ProgressCharts(ui_->chartsHost);
  auto* charts_layout = new QVBoxLayout(ui_->chartsHost);
  charts_layout->setContentsMargins(0, 0, 0, 0);
  charts_layout->addWidget(charts_);
  results_file_ = temp_dir_.isValid() ? temp_dir_.filePath("results.json") : QString();

  buildTable();
  ui_->splitter->setStretchFactor(0, 2);
  ui_->splitter->setStretchFactor(1, 3);
  auto* rh = ui_->resultsTable->horizontalHeader();
  rh->setSectionResizeMode(0, QHeaderView::Stretch);
  for (int c = 1; c < 4; ++c)
    rh->setSectionResizeMode(c, QHeaderView::ResizeToContents);
  QFont mono = ui_->outputEdit->font();
  mono.setFamily("Monospace");
  mono.setStyleHint(QFont::TypeWriter);
  mono.setPointSizeF(std::max(7.0, mono.pointSizeF() - 1));
  ui_->outputEdit->setFont(mono);
  ui_->commandEdit->setFont(mono);

  connect(ui_->calibrateButton, &QPushButton::clicked, this, &CalibrationTab::onCalibrateClicked);
  connect(ui_->stopButton, &QPushButton::clicked, this, &CalibrationTab::onStopClicked);
  connect(ui_->copyButton, &QPushButton::clicked, this, &CalibrationTab::onCopyClicked);
  connect(ui_->helpButton, &QPushButton::clicked, this, &CalibrationTab::onHelpClicked);
  connect(ui_->argsTable, &QTableWidget::itemChanged, this, &CalibrationTab::onArgumentsEdited);
  connect(ui_->resultTabs, &QTabWidget::currentChanged, this, &CalibrationTab::settingsChanged);
  updateCommandLine();
  updateButtons();
}

CalibrationTab::~CalibrationTab()
{
  if (process_)
  {
    process_->disconnect(this);
    process_->kill();
    process_->waitForFinished(500);
  }
}

void CalibrationTab::initializeRos()
{
  if (ros_ready_)
    return;
  ros_ready_ = true;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  progress_sub_ = nh_.subscribe("/calibrate/progress", 100, &CalibrationTab::onProgress, this);
}

void CalibrationTab::setCalibrateCommand(const QString& program, const QStringList& prefix_args)
{
  program_ = program;
  prefix_args_ = prefix_args;
  custom_command_ = true;
  updateCommandLine();
}

// ---------------------------------------------------------------- the arguments table

int CalibrationTab::addRow(const QString& flag, const QString& label, QWidget* editor, bool checkable)
{
  QTableWidget* t = ui_->argsTable;
  const int r = t->rowCount();
  t->insertRow(r);
  auto* item = new QTableWidgetItem(QStringLiteral("%1  %2").arg(flag, label));
  item->setData(Qt::UserRole, flag);
  QString help;
  for (const auto& h : calibrateFlagHelp())
    if (h.flag == flag)
      help = h.description;
  item->setToolTip(help);
  if (checkable)
  {
    item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
    item->setCheckState(Qt::Unchecked);
  }
  else
    item->setFlags(Qt::ItemIsEnabled);
  t->setItem(r, 0, item);
  if (editor)
    t->setCellWidget(r, 1, editor);
  else
  {
    auto* desc = new QTableWidgetItem(help);
    desc->setFlags(Qt::ItemIsEnabled);
    desc->setForeground(t->palette().color(QPalette::Disabled, QPalette::Text));
    desc->setToolTip(help);
    t->setItem(r, 1, desc);
  }
  row_of_flag_.insert(flag, r);
  return r;
}

void CalibrationTab::buildTable()
{
  QTableWidget* t = ui_->argsTable;
  t->setRowCount(0);
  t->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  t->verticalHeader()->setDefaultSectionSize(26);
  // Editing a value ticks its argument: nobody types a seed they do not want used.
  auto ticks = [this](const QString& flag) {
    return [this, flag]() {
      if (!loading_)
        setChecked(flag, true);
    };
  };

  json_edit_ = new QLineEdit;
  json_edit_->setObjectName("jsonEdit");
  json_edit_->setPlaceholderText("dataset.json (required)");
  auto* json_browse = new QToolButton;
  json_browse->setText("…");
  json_browse->setToolTip("Choose the dataset file");
  connect(json_browse, &QToolButton::clicked, this, [this]() {
    const QString f = QFileDialog::getOpenFileName(this, "Dataset for calibrate", json_edit_->text(), "Dataset (*.json)");
    if (!f.isEmpty())
      json_edit_->setText(f);
  });
  connect(json_edit_, &QLineEdit::textChanged, this, &CalibrationTab::onArgumentsEdited);
  addRow("-json", "Dataset", row({ json_edit_, json_browse }, json_edit_), false);

  addRow("-v", "Verbose", nullptr);
  addRow("-vo", "View optimization", nullptr);
  addRow("-rv", "ROS visualization", nullptr);
  addRow("-si", "Show images", nullptr);
  addRow("-oi", "Optimize intrinsics", nullptr);

  sr_spin_ = new QSpinBox;
  sr_spin_->setObjectName("srSpin");
  sr_spin_->setRange(1, 100000);
  sr_spin_->setValue(1);
  connect(sr_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, ticks("-sr"));
  addRow("-sr", "Sample residuals", row({ sr_spin_ }));

  ss_spin_ = new QSpinBox;
  ss_spin_->setObjectName("ssSpin");
  ss_spin_->setRange(0, 2147483647);
  connect(ss_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, ticks("-ss"));
  addRow("-ss", "Sample seed", row({ ss_spin_ }));

  addRow("-ajf", "All joints fixed", nullptr);
  addRow("-uic", "Use incomplete collections", nullptr);
  addRow("-rpd", "Remove partial detections", nullptr);

  nig_t_spin_ = new QDoubleSpinBox;
  nig_t_spin_->setObjectName("nigTranslationSpin");
  nig_t_spin_->setRange(0, 10);
  nig_t_spin_->setDecimals(3);
  nig_t_spin_->setSingleStep(0.01);
  nig_t_spin_->setSuffix(" m");
  nig_t_spin_->setValue(0.1);
  nig_r_spin_ = new QDoubleSpinBox;
  nig_r_spin_->setObjectName("nigRotationSpin");
  nig_r_spin_->setRange(0, 3.1416);
  nig_r_spin_->setDecimals(3);
  nig_r_spin_->setSingleStep(0.01);
  nig_r_spin_->setSuffix(" rad");
  nig_r_spin_->setValue(0.1);
  connect(nig_t_spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, ticks("-nig"));
  connect(nig_r_spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, ticks("-nig"));
  addRow("-nig", "Noisy initial guess", row({ nig_t_spin_, nig_r_spin_ }));

  ssf_button_ = new QToolButton;
  ssf_button_->setObjectName("ssfButton");
  ssf_button_->setPopupMode(QToolButton::InstantPopup);
  ssf_button_->setToolButtonStyle(Qt::ToolButtonTextOnly);
  ssf_button_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  ssf_menu_ = new QMenu(ssf_button_);
  ssf_button_->setMenu(ssf_menu_);
  addRow("-ssf", "Sensors", row({ ssf_button_ }, ssf_button_));
  rebuildSensorMenu({}, {});

  csf_min_spin_ = new QSpinBox;
  csf_min_spin_->setObjectName("csfMinSpin");
  csf_max_spin_ = new QSpinBox;
  csf_max_spin_->setObjectName("csfMaxSpin");
  for (QSpinBox* s : { csf_min_spin_, csf_max_spin_ })
  {
    s->setRange(0, 99999);
    connect(s, QOverload<int>::of(&QSpinBox::valueChanged), this, ticks("-csf"));
  }
  connect(csf_min_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, [this](int v) {
    if (csf_max_spin_->value() < v)
      csf_max_spin_->setValue(v);
  });
  connect(csf_max_spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, [this](int v) {
    if (csf_min_spin_->value() > v)
      csf_min_spin_->setValue(v);
  });
  addRow("-csf", "Collections", row({ small("from"), csf_min_spin_, small("to"), csf_max_spin_ }));

  auto file_row = [this, &ticks](QLineEdit*& edit, const QString& name, const QString& flag, const QString& filter) {
    edit = new QLineEdit;
    edit->setObjectName(name);
    auto* browse = new QToolButton;
    browse->setText("…");
    QLineEdit* e = edit;
    connect(browse, &QToolButton::clicked, this, [this, e, filter]() {
      const QString f = QFileDialog::getSaveFileName(this, "Output file", e->text(), filter);
      if (!f.isEmpty())
        e->setText(f);
    });
    connect(edit, &QLineEdit::textEdited, this, ticks(flag));
    connect(edit, &QLineEdit::textChanged, this, &CalibrationTab::onArgumentsEdited);
    return row({ edit, browse }, edit);
  };
  addRow("-ox", "Output xacro", file_row(ox_edit_, "oxEdit", "-ox", "URDF / xacro (*.urdf *.xacro *.urdf.xacro)"));
  addRow("-oj", "Output json", file_row(oj_edit_, "ojEdit", "-oj", "Dataset (*.json)"));
  addRow("-ipg", "Initial pose ghost", nullptr);
  addRow("-phased", "Phased execution", nullptr);

  loss_combo_ = new QComboBox;
  loss_combo_->setObjectName("lossCombo");
  loss_combo_->addItems({ "linear", "huber", "soft_l1" });
  connect(loss_combo_, &QComboBox::textActivated, this, ticks("-loss"));
  addRow("-loss", "Robust loss", row({ loss_combo_ }));
}

QTableWidgetItem* CalibrationTab::rowItem(const QString& flag) const
{
  return row_of_flag_.contains(flag) ? ui_->argsTable->item(row_of_flag_[flag], 0) : nullptr;
}

bool CalibrationTab::isChecked(const QString& flag) const
{
  const QTableWidgetItem* item = rowItem(flag);
  return item && item->checkState() == Qt::Checked;
}

void CalibrationTab::setChecked(const QString& flag, bool on)
{
  if (QTableWidgetItem* item = rowItem(flag))
    item->setCheckState(on ? Qt::Checked : Qt::Unchecked);  // itemChanged updates the command line
  updateCommandLine();
}

void CalibrationTab::rebuildSensorMenu(const QStringList& sensors, const QStringList& checked)
{
  ssf_menu_->clear();
  for (const QString& s : sensors)
  {
    QAction* a = ssf_menu_->addAction(s);
    a->setObjectName("ssf_" + s);
    a->setCheckable(true);
    a->setChecked(checked.contains(s));
    connect(a, &QAction::toggled, this, [this]() {
      setChecked("-ssf", true);
      onArgumentsEdited();
    });
  }
  if (sensors.isEmpty())
    ssf_menu_->addAction("(load a config to list the sensors)")->setEnabled(false);
  const QStringList now = checkedSensors();
  ssf_button_->setText(now.isEmpty() ? QStringLiteral("(none selected)") : now.join(", "));
}

QStringList CalibrationTab::checkedSensors() const
{
  QStringList out;
  for (QAction* a : ssf_menu_->actions())
    if (a->isCheckable() && a->isChecked())
      out << a->text();
  return out;
}

CalibrateOptions CalibrationTab::options() const
{
  CalibrateOptions o;
  o.json_file = json_edit_->text().trimmed();
  o.verbose = isChecked("-v");
  o.view_optimization = isChecked("-vo");
  o.ros_visualization = isChecked("-rv");
  o.show_images = isChecked("-si");
  o.optimize_intrinsics = isChecked("-oi");
  o.use_sample_residuals = isChecked("-sr");
  o.sample_residuals = sr_spin_->value();
  o.use_sample_seed = isChecked("-ss");
  o.sample_seed = ss_spin_->value();
  o.all_joints_fixed = isChecked("-ajf");
  o.use_incomplete_collections = isChecked("-uic");
  o.remove_partial_detections = isChecked("-rpd");
  o.use_noisy_initial_guess = isChecked("-nig");
  o.noise_translation_m = nig_t_spin_->value();
  o.noise_rotation_rad = nig_r_spin_->value();
  o.use_sensor_selection = isChecked("-ssf");
  o.selected_sensors = checkedSensors();
  o.use_collection_range = isChecked("-csf");
  o.collection_min = csf_min_spin_->value();
  o.collection_max = csf_max_spin_->value();
  o.use_output_xacro = isChecked("-ox");
  o.output_xacro = ox_edit_->text().trimmed();
  o.use_output_json = isChecked("-oj");
  o.output_json = oj_edit_->text().trimmed();
  o.initial_pose_ghost = isChecked("-ipg");
  o.phased = isChecked("-phased");
  o.use_loss = isChecked("-loss");
  o.loss = loss_combo_->currentText();
  o.results_file = results_file_;
  return o;
}

void CalibrationTab::setOptions(const CalibrateOptions& o)
{
  loading_ = true;
  const QSignalBlocker block(ui_->argsTable);
  json_edit_->setText(o.json_file);
  sr_spin_->setValue(o.sample_residuals);
  ss_spin_->setValue(o.sample_seed);
  nig_t_spin_->setValue(o.noise_translation_m);
  nig_r_spin_->setValue(o.noise_rotation_rad);
  csf_max_spin_->setMaximum(std::max(csf_max_spin_->maximum(), o.collection_max));
  csf_min_spin_->setValue(o.collection_min);
  csf_max_spin_->setValue(o.collection_max);
  ox_edit_->setText(o.output_xacro);
  oj_edit_->setText(o.output_json);
  loss_combo_->setCurrentText(o.loss);
  QStringList sensors;
  for (QAction* a : ssf_menu_->actions())
    if (a->isCheckable())
      sensors << a->text();
  for (const QString& s : o.selected_sensors)
    if (!sensors.contains(s))
      sensors << s;
  rebuildSensorMenu(sensors, o.selected_sensors);
  const QMap<QString, bool> flags = {
    { "-v", o.verbose },
    { "-vo", o.view_optimization },
    { "-rv", o.ros_visualization },
    { "-si", o.show_images },
    { "-oi", o.optimize_intrinsics },
    { "-sr", o.use_sample_residuals },
    { "-ss", o.use_sample_seed },
    { "-ajf", o.all_joints_fixed },
    { "-uic", o.use_incomplete_collections },
    { "-rpd", o.remove_partial_detections },
    { "-nig", o.use_noisy_initial_guess },
    { "-ssf", o.use_sensor_selection },
    { "-csf", o.use_collection_range },
    { "-ox", o.use_output_xacro },
    { "-oj", o.use_output_json },
    { "-ipg", o.initial_pose_ghost },
    { "-phased", o.phased },
    { "-loss", o.use_loss },
  };
  for (auto it = flags.begin(); it != flags.end(); ++it)
    if (QTableWidgetItem* item = rowItem(it.key()))
      item->setCheckState(it.value() ? Qt::Checked : Qt::Unchecked);
  loading_ = false;
  updateCommandLine();
}

QStringList CalibrationTab::arguments() const
{
  return calibrateArguments(options());
}

QString CalibrationTab::commandLine() const
{
  return commandLineForDisplay(program_, prefix_args_ + arguments());
}

void CalibrationTab::onArgumentsEdited()
{
  if (loading_)
    return;
  updateCommandLine();
  Q_EMIT settingsChanged();
}

void CalibrationTab::updateCommandLine()
{
  if (!ssf_button_ || !json_edit_)
    return;
  const QStringList now = checkedSensors();
  ssf_button_->setText(now.isEmpty() ? QStringLiteral("(none selected)") : now.join(", "));
  const QString line = commandLine();
  if (ui_->commandEdit->toPlainText() != line)
    ui_->commandEdit->setPlainText(line);
  updateButtons();
}

void CalibrationTab::setConfig(const ConfigSummary& summary)
{
  QStringList sensors;
  for (const SensorInfo& s : summary.sensors)
    sensors << s.name;
  QStringList checked = checkedSensors();
  if (checked.isEmpty())
    checked = sensors;  // default: every sensor
  rebuildSensorMenu(sensors, checked);
  updateCommandLine();
}

void CalibrationTab::setDataset(const QStringList& collections, const QString& dataset_path)
{
  if (!dataset_path.isEmpty())
  {
    const QString now = json_edit_->text().trimmed();
    if (now.isEmpty() || now == auto_json_)
    {
      auto_json_ = dataset_path;
      json_edit_->setText(dataset_path);
    }
  }
  if (!collections.isEmpty())
  {
    bool ok_first = false, ok_last = false;
    const int first = collections.first().toInt(&ok_first);
    const int last = collections.last().toInt(&ok_last);
    if (ok_first && ok_last && !isChecked("-csf"))
    {
      const QSignalBlocker b1(csf_min_spin_);
      const QSignalBlocker b2(csf_max_spin_);
      csf_min_spin_->setValue(first);
      csf_max_spin_->setValue(last);
    }
    for (QSpinBox* s : { csf_min_spin_, csf_max_spin_ })
      s->setToolTip(QStringLiteral("The dataset has %1 collections (%2 … %3)")
                        .arg(collections.size())
                        .arg(collections.first(), collections.last()));
  }
  updateCommandLine();
}

// ---------------------------------------------------------------- buttons

void CalibrationTab::onCopyClicked()
{
  QApplication::clipboard()->setText(commandLine());
  setRunStatus("Command line copied to the clipboard.");
}

void CalibrationTab::onHelpClicked()
{
  QString text = "<p><b>rosrun atom_rviz_calibration calibrate</b> arguments:</p><table>";
  for (const auto& h : calibrateFlagHelp())
    text += QStringLiteral("<tr><td><tt>%1&nbsp;%2</tt>&nbsp;&nbsp;</td><td>%3</td></tr>")
                .arg(h.flag, h.syntax.toHtmlEscaped(), h.description.toHtmlEscaped());
  text += "</table>";
  QMessageBox box(QMessageBox::Information, "Calibrate arguments", text, QMessageBox::Ok, this);
  box.setTextFormat(Qt::RichText);
  box.exec();
}

void CalibrationTab::updateButtons()
{
  const bool run = running();
  ui_->calibrateButton->setEnabled(!run && !json_edit_->text().trimmed().isEmpty());
  ui_->calibrateButton->setToolTip(json_edit_->text().trimmed().isEmpty() ? "Choose the dataset (-json) first"
                                                                          : "Run calibrate with these arguments");
  ui_->stopButton->setEnabled(run);
  ui_->argsTable->setEnabled(!run);
}

void CalibrationTab::onCalibrateClicked()
{
  if (running())
    return;
  const QStringList args = arguments();
  if (json_edit_->text().trimmed().isEmpty())
  {
    setRunStatus("Choose the dataset (-json) first.", true);
    return;
  }
  if (!results_file_.isEmpty())
    QFile::remove(results_file_);  // never show a previous run's results as this one's
  ui_->outputEdit->clear();
  ui_->resultsTable->setRowCount(0);
  ui_->resultsSummaryLabel->setText("Running…");
  charts_->reset();
  last_iteration_ = -1;
  stop_requested_ = false;

  auto* p = new QProcess(this);
  process_ = p;
  p->setProcessChannelMode(QProcess::MergedChannels);
  connect(p, &QProcess::readyReadStandardOutput, this, &CalibrationTab::onProcessOutput);
  connect(p, QOverload<int, QProcess::ExitStatus>::of(&QProcess::finished), this, &CalibrationTab::onProcessFinished);
  connect(p, &QProcess::errorOccurred, this, [this, p](QProcess::ProcessError e) {
    if (e != QProcess::FailedToStart || p != process_)
      return;
    setRunStatus(QStringLiteral("Could not start %1: %2").arg(program_, p->errorString()), true);
    ui_->resultsSummaryLabel->setText("No results: calibrate did not start.");
    process_ = nullptr;
    p->deleteLater();
    updateButtons();
  });
  ui_->outputEdit->appendPlainText("$ " + commandLine());
  run_clock_.start();
  const QString direct = custom_command_ ? QString() : findPackageExecutable("atom_rviz_calibration", "calibrate");
  if (!direct.isEmpty())
    p->start(direct, args);  // exactly what rosrun would exec, without its package search
  else
    p->start(program_, prefix_args_ + args);
  setRunStatus("Running calibrate…");
  ui_->resultTabs->setCurrentWidget(ui_->progressPage);
  updateButtons();
  Q_EMIT settingsChanged();
}

void CalibrationTab::onStopClicked()
{
  if (!process_)
    return;
  stop_requested_ = true;
  setRunStatus("Stopping calibrate…");
  process_->terminate();
  QPointer<QProcess> p = process_;
  QTimer::singleShot(kKillAfterMs, this, [p]() {
    if (p && p->state() != QProcess::NotRunning)
      p->kill();
  });
}

void CalibrationTab::onProcessOutput()
{
  if (!process_)
    return;
  const QString text = QString::fromUtf8(process_->readAllStandardOutput());
  QScrollBar* bar = ui_->outputEdit->verticalScrollBar();
  const bool at_end = bar->value() == bar->maximum();
  ui_->outputEdit->moveCursor(QTextCursor::End);
  ui_->outputEdit->insertPlainText(text);
  if (at_end)
    bar->setValue(bar->maximum());
}

void CalibrationTab::onProcessFinished(int exit_code, QProcess::ExitStatus status)
{
  QProcess* p = process_;
  if (!p)
    return;
  onProcessOutput();
  process_ = nullptr;
  p->deleteLater();
  const double secs = run_clock_.elapsed() / 1000.0;
  if (stop_requested_)
    setRunStatus(QStringLiteral("Stopped after %1 s.").arg(secs, 0, 'f', 1), true);
  else if (status == QProcess::CrashExit)
    setRunStatus(QStringLiteral("calibrate crashed after %1 s (see Output).").arg(secs, 0, 'f', 1), true);
  else if (exit_code != 0)
    setRunStatus(QStringLiteral("calibrate failed (exit code %1) after %2 s — see Output.").arg(exit_code).arg(secs, 0, 'f', 1),
                 true);
  else
    setRunStatus(QStringLiteral("calibrate finished in %1 s.").arg(secs, 0, 'f', 1));
  loadResults();
  updateButtons();
}

void CalibrationTab::loadResults()
{
  QFile f(results_file_);
  if (results_file_.isEmpty() || !f.open(QIODevice::ReadOnly))
  {
    ui_->resultsSummaryLabel->setText("No results file was written (" + results_file_ + ").");
    ui_->resultTabs->setCurrentWidget(ui_->outputPage);
    return;
  }
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &err);
  if (err.error != QJsonParseError::NoError || !doc.isObject())
  {
    ui_->resultsSummaryLabel->setText(QStringLiteral("The results file is not valid JSON: %1").arg(err.errorString()));
    return;
  }
  const QJsonObject root = doc.object();
  const QJsonObject sensors = root.value("sensors").toObject();
  QTableWidget* t = ui_->resultsTable;
  t->setRowCount(0);
  for (auto it = sensors.begin(); it != sensors.end(); ++it)
  {
    const QJsonObject s = it.value().toObject();
    const int r = t->rowCount();
    t->insertRow(r);
    const QString modality = s.value("modality").toString();
    auto* name = new QTableWidgetItem(modality.isEmpty() ? it.key() : QStringLiteral("%1 (%2)").arg(it.key(), modality));
    name->setToolTip(QStringLiteral("%1 residuals").arg(s.value("n_residuals").toInt()));
    t->setItem(r, 0, name);
    t->setItem(r, 1, new QTableWidgetItem(formatRms(s.value("rms").toDouble(), s.value("units").toString())));
    t->setItem(r, 2, new QTableWidgetItem(pair(s.value("sigma_translation_mm"), s.value("sigma_rotation_deg"), 2, 3)));
    t->setItem(r, 3, new QTableWidgetItem(pair(s.value("error_translation_mm"), s.value("error_rotation_deg"), 2, 3)));
    for (int c = 1; c < 4; ++c)
      t->item(r, c)->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  }
  const QJsonObject outputs = root.value("outputs").toObject();
  QString summary = QStringLiteral("<b>%1</b> after %2 iterations, %3 s. %4")
                        .arg(root.value("status").toString("done").toHtmlEscaped())
                        .arg(root.value("iterations").toInt())
                        .arg(root.value("elapsed").toDouble(), 0, 'f', 1)
                        .arg(root.value("message").toString().toHtmlEscaped());
  for (const QString& key : { QStringLiteral("urdf"), QStringLiteral("json") })
    if (!outputs.value(key).toString().isEmpty())
      summary += QStringLiteral("<br>%1: %2").arg(key.toUpper(), outputs.value(key).toString().toHtmlEscaped());
  ui_->resultsSummaryLabel->setText(summary);
  ui_->resultTabs->setCurrentWidget(ui_->resultsPage);
}

void CalibrationTab::onProgress(const OptimizationProgressConstPtr& msg)
{
  const int iteration = static_cast<int>(msg->iteration);
  if (msg->status == "starting" || iteration < last_iteration_)
    charts_->reset();  // a new run
  last_iteration_ = iteration;
  QStringList names, units;
  QVector<double> rms;
  for (size_t i = 0; i < msg->sensor_names.size(); ++i)
  {
    names << QString::fromStdString(msg->sensor_names[i]);
    rms << (i < msg->sensor_rms.size() ? msg->sensor_rms[i] : 0.0);
    units << (i < msg->sensor_units.size() ? QString::fromStdString(msg->sensor_units[i]) : QString());
  }
  charts_->addIteration(iteration, msg->total_error, names, rms, units);
  const QString status = QString::fromStdString(msg->status);
  const QString line = QStringLiteral("%1 — iteration %2, total error %3, %4 s")
                           .arg(status)
                           .arg(iteration)
                           .arg(msg->total_error, 0, 'g', 4)
                           .arg(msg->elapsed, 0, 'f', 1);
  if (running() || !stop_requested_)
    setRunStatus(msg->message.empty() ? line : line + " — " + QString::fromStdString(msg->message), status == "failed");
}

void CalibrationTab::setRunStatus(const QString& text, bool error)
{
  ui_->runStatusLabel->setText(text);
  ui_->runStatusLabel->setStyleSheet(error ? "color: #c62828;" : "");
}

// ---------------------------------------------------------------- .rviz settings

void CalibrationTab::save(rviz::Config config) const
{
  const CalibrateOptions o = options();
  rviz::Config c = config.mapMakeChild("Arguments");
  c.mapSetValue("json", o.json_file);
  QStringList flags;
  for (auto it = row_of_flag_.begin(); it != row_of_flag_.end(); ++it)
    if (isChecked(it.key()))
      flags << it.key();
  c.mapSetValue("checked", flags.join(' '));
  c.mapSetValue("sr", o.sample_residuals);
  c.mapSetValue("ss", o.sample_seed);
  c.mapSetValue("nig_t", o.noise_translation_m);
  c.mapSetValue("nig_r", o.noise_rotation_rad);
  c.mapSetValue("ssf", o.selected_sensors.join(','));
  c.mapSetValue("csf_min", o.collection_min);
  c.mapSetValue("csf_max", o.collection_max);
  c.mapSetValue("ox", o.output_xacro);
  c.mapSetValue("oj", o.output_json);
  c.mapSetValue("loss", o.loss);
  config.mapSetValue("Result Tab", ui_->resultTabs->currentIndex());
}

void CalibrationTab::load(const rviz::Config& config)
{
  const rviz::Config c = config.mapGetChild("Arguments");
  if (c.isValid())
  {
    CalibrateOptions o;
    QString s;
    int i = 0;
    float f = 0;
    if (c.mapGetString("json", &s))
      o.json_file = s;
    QStringList flags;
    if (c.mapGetString("checked", &s))
      flags = s.split(' ', Qt::SkipEmptyParts);
    if (c.mapGetInt("sr", &i))
      o.sample_residuals = i;
    if (c.mapGetInt("ss", &i))
      o.sample_seed = i;
    if (c.mapGetFloat("nig_t", &f))
      o.noise_translation_m = f;
    if (c.mapGetFloat("nig_r", &f))
      o.noise_rotation_rad = f;
    if (c.mapGetString("ssf", &s))
      o.selected_sensors = s.split(',', Qt::SkipEmptyParts);
    if (c.mapGetInt("csf_min", &i))
      o.collection_min = i;
    if (c.mapGetInt("csf_max", &i))
      o.collection_max = i;
    if (c.mapGetString("ox", &s))
      o.output_xacro = s;
    if (c.mapGetString("oj", &s))
      o.output_json = s;
    if (c.mapGetString("loss", &s))
      o.loss = s;
    o.verbose = flags.contains("-v");
    o.view_optimization = flags.contains("-vo");
    o.ros_visualization = flags.contains("-rv");
    o.show_images = flags.contains("-si");
    o.optimize_intrinsics = flags.contains("-oi");
    o.use_sample_residuals = flags.contains("-sr");
    o.use_sample_seed = flags.contains("-ss");
    o.all_joints_fixed = flags.contains("-ajf");
    o.use_incomplete_collections = flags.contains("-uic");
    o.remove_partial_detections = flags.contains("-rpd");
    o.use_noisy_initial_guess = flags.contains("-nig");
    o.use_sensor_selection = flags.contains("-ssf");
    o.use_collection_range = flags.contains("-csf");
    o.use_output_xacro = flags.contains("-ox");
    o.use_output_json = flags.contains("-oj");
    o.initial_pose_ghost = flags.contains("-ipg");
    o.phased = flags.contains("-phased");
    o.use_loss = flags.contains("-loss");
    setOptions(o);
  }
  int tab = 0;
  if (config.mapGetInt("Result Tab", &tab))
    ui_->resultTabs->setCurrentIndex(tab);
}

}  // namespace atom_rviz_calibration
