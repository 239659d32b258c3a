#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"

#include <QComboBox>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QJsonDocument>
#include <QLineEdit>
#include <QMessageBox>
#include <QTabBar>
#include <QTimer>

#include <ros/console.h>

#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/configuration/config_form.h"
#include "atom_rviz_calibration/tabs/configuration/config_joints.h"
#include "atom_rviz_calibration/tabs/configuration/config_pages.h"
#include "atom_rviz_calibration/tabs/configuration/live_check.h"
#include "atom_rviz_calibration/tabs/configuration/node_reload.h"
#include "atom_rviz_calibration/tabs/configuration/printable_target.h"
#include "ui_config_pattern_page.h"
#include "ui_config_sensors_page.h"
#include "ui_configuration_tab.h"

namespace atom_rviz_calibration
{
namespace
{
const QColor kProblemColour(0xc6, 0x28, 0x28);

QStringList strings(const QJsonValue& v)
{
  QStringList out;
  for (const QJsonValue& s : v.toArray())
    out << s.toString();
  return out;
}
}  // namespace

ConfigurationTab::ConfigurationTab(QWidget* parent)
  : QWidget(parent)
  , ui_(std::make_unique<Ui::ConfigurationTab>())
  , tool_(new ConfigToolClient(this))
  , schema_tool_(new ConfigToolClient(this))
  , live_tool_(new ConfigToolClient(this))
  , links_tool_(new ConfigToolClient(this))
  , live_(new LiveCheck(live_tool_, this))
{
  ui_->setupUi(this);
  reload_ = new NodeReload(ui_->restartHintLabel, this);
  target_ = new PrintableTarget(ui_->patternPage->ui()->printTargetButton, ui_->patternPage->ui()->targetLabel, tool_, this);
  form_ = new ConfigForm(ui_->generalPage, ui_->patternPage, ui_->sensorsPage, ui_->subTabs, this);
  joints_page_ = new ConfigJointsPage;
  ui_->subTabs->addTab(joints_page_, "Joints && TFs");
  connect(joints_page_, &ConfigJointsPage::edited, form_, &ConfigForm::setChange);
  ui_->problemsList->hide();
  ui_->updateButton->setEnabled(false);
  setSensorButtonsEnabled(false);

  connect(form_, &ConfigForm::edited, this, [this](int pending) {
    target_->setConfig(path_, pending);
    setStatus(QStringLiteral("%1 unsaved change(s) — checking…").arg(pending));
    live_->schedule(form_->changes());
  });
  connect(live_, &LiveCheck::checked, this, &ConfigurationTab::onLiveChecked);
  connect(live_, &LiveCheck::unavailable, this, [this](const QString& why) {
    setStatus(QStringLiteral("%1 unsaved change(s) — %2.").arg(form_->changes().size()).arg(why), true);
  });
  const auto* sensors = ui_->sensorsPage->ui();
  connect(sensors->addSensorButton, &QPushButton::clicked, this, &ConfigurationTab::onAddSensorClicked);
  connect(sensors->removeSensorButton, &QPushButton::clicked, this, &ConfigurationTab::onRemoveSensorClicked);
  connect(sensors->sensorCombo, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          [this]() { setSensorButtonsEnabled(!path_.isEmpty()); });
  connect(ui_->loadButton, &QPushButton::clicked, this, &ConfigurationTab::onLoadClicked);
  connect(ui_->browseButton, &QPushButton::clicked, this, &ConfigurationTab::onBrowseClicked);
  connect(ui_->updateButton, &QPushButton::clicked, this, &ConfigurationTab::onUpdateClicked);
  connect(ui_->packageEdit, &QLineEdit::returnPressed, this, &ConfigurationTab::onLoadClicked);
  connect(ui_->packageEdit, &QLineEdit::editingFinished, this, [this]() {
    if (ui_->packageEdit->text().trimmed() != package_)
    {
      package_ = ui_->packageEdit->text().trimmed();
      Q_EMIT settingsChanged();
    }
  });
  connect(ui_->problemsList, &QListWidget::itemClicked, this, &ConfigurationTab::onProblemActivated);
  connect(ui_->subTabs, &QTabWidget::currentChanged, this, &ConfigurationTab::settingsChanged);
  // Next turn of the event loop: whoever made this tab may still point configTool() elsewhere.
  // (A config loaded at start-up goes first: the schema follows it, so the two processes do not
  // compete for the CPU while RViz and the back end start.)
  QTimer::singleShot(0, this, [this]() {
    if (!startup_load_)
      fetchSchema();
  });
}

ConfigurationTab::~ConfigurationTab() = default;

const QMultiMap<QString, QString>& ConfigurationTab::problems() const
{
  return form_->problems();
}

const QJsonObject& ConfigurationTab::pendingChanges() const
{
  return form_->changes();
}

void ConfigurationTab::save(rviz::Config config) const
{
  config.mapSetValue("Package", ui_->packageEdit->text().trimmed());
  config.mapSetValue("Config File", path_);
  config.mapSetValue("Sub Tab", ui_->subTabs->currentIndex());
}

void ConfigurationTab::load(const rviz::Config& config)
{
  QString package, path;
  int sub_tab = 0;
  if (config.mapGetString("Package", &package))
  {
    ui_->packageEdit->setText(package);
    package_ = package;
  }
  if (config.mapGetInt("Sub Tab", &sub_tab))
    ui_->subTabs->setCurrentIndex(sub_tab);
  startup_load_ = (config.mapGetString("Config File", &path) && !path.isEmpty()) || !package_.isEmpty();
  startup_load_pending_ = startup_load_;
  if (!path.isEmpty())
    QTimer::singleShot(0, this, [this, path]() { loadFile(path); });
  else if (!package_.isEmpty())
    QTimer::singleShot(0, this, &ConfigurationTab::onLoadClicked);
}

// ---------------------------------------------------------------- schema

void ConfigurationTab::fetchSchema()
{
  if (schema_started_)
    return;
  schema_started_ = true;
  schema_tool_->copyCommandFrom(*tool_);
  schema_tool_->start({ "schema" }, {}, [this](const QJsonObject& r) { onSchemaDone(r); });
}

void ConfigurationTab::onSchemaDone(const QJsonObject& reply)
{
  schema_done_ = true;
  if (links_wanted_)
    fetchLinks();
  const QStringList modalities = strings(reply.value("modalities"));
  const QStringList pattern_types = strings(reply.value("pattern_types"));
  const QStringList dictionaries = strings(reply.value("dictionaries"));
  if (!reply.value("ok").toBool() || modalities.isEmpty() || pattern_types.isEmpty() || dictionaries.isEmpty())
  {
    const QString why = reply.value("ok").toBool()
                            ? QStringLiteral("its answer has no modalities, pattern_types or dictionaries list")
                            : reply.value("error").toString("no reason given");
    setStatus(QStringLiteral("%1 schema failed (%2): the modality, pattern type and dictionary lists only show the "
                             "file's values.")
                  .arg(schema_tool_->commandDescription(), why),
              true);
    return;
  }
  form_->setSchema(modalities, pattern_types, dictionaries);
}

// ---------------------------------------------------------------- find / load / save

void ConfigurationTab::loadPath(const QString& path)
{
  loadFile(path);
}

void ConfigurationTab::onLoadClicked()
{
  if (!discardEdits("load the file again"))
    return;
  const QString package = ui_->packageEdit->text().trimmed();
  if (package.isEmpty())
  {
    if (!path_.isEmpty())
      loadFile(path_);
    else
      setStatus("Enter the ROS package that holds calibration/config.yml, or use Browse… to pick a file.", true);
    return;
  }
  if (package != package_)
  {
    package_ = package;
    startup_load_pending_ = false;
    Q_EMIT settingsChanged();
  }
  load_clock_.start();  // Load File: find + load
  if (found_.contains(package))
  {
    loadFile(found_.value(package), true);  // found before: only the load (one process, not two)
    return;
  }
  setBusy(true, QStringLiteral("Looking for package '%1'…").arg(package));
  tool_->start({ "find", package }, {}, [this](const QJsonObject& r) { onFindDone(r); });
}

void ConfigurationTab::onFindDone(const QJsonObject& reply)
{
  setBusy(false, {});
  if (!reply.value("ok").toBool())
  {
    load_clock_.invalidate();
    setStatus(reply.value("error").toString("config_tool gave no reason"), true);
    fetchSchema();
    return;
  }
  found_.insert(package_, reply.value("path").toString());
  loadFile(reply.value("path").toString(), true);
}

void ConfigurationTab::onBrowseClicked()
{
  if (!discardEdits("open another file"))
    return;
  const QString start = path_.isEmpty() ? QString() : QFileInfo(path_).absolutePath();
  const QString file =
      QFileDialog::getOpenFileName(this, "Open calibration config", start, "Calibration config (*.yml *.yaml);;All files (*)");
  if (!file.isEmpty())
    loadFile(file);
}

void ConfigurationTab::loadFile(const QString& path, bool found)
{
  if (tool_->busy())
    return;
  setBusy(true, QStringLiteral("Loading %1…").arg(path));
  if (!found || !load_clock_.isValid())
    load_clock_.start();
  tool_->start({ "load", path }, {}, [this](const QJsonObject& r) { onLoadDone(r); });
}

void ConfigurationTab::onLoadDone(const QJsonObject& reply)
{
  setBusy(false, {});
  fetchSchema();  // after the first load (no-op once asked)
  if (!reply.value("ok").toBool())
  {
    startup_load_pending_ = false;
    found_.remove(package_);  // the file may have moved: find it again next time
    load_clock_.invalidate();
    after_load_note_.clear();
    setStatus(reply.value("error").toString("config_tool gave no reason"), true);
    return;
  }
  const QString path = reply.value("path").toString();
  const bool path_changed = path != path_;
  path_ = path;
  if (load_clock_.isValid())
    ROS_INFO("ATOM Calibration panel: loaded %s in %.2f s", path_.toStdString().c_str(), load_clock_.elapsed() / 1000.0);
  load_clock_.invalidate();
  form_->setConfig(reply.value("config").toObject(), reply.value("version"));
  joints_page_->setConfig(reply.value("config").toObject().value("joints").toObject(),
                          reply.value("config").toObject().value("additional_tfs").toObject());
  live_tool_->copyCommandFrom(*tool_);
  live_->setPath(path_);
  if (schema_done_)
    fetchLinks();
  else
    links_wanted_ = true;  // after the schema
  setSensorButtonsEnabled(true);
  target_->setConfig(path_, 0);
  ui_->updateButton->setEnabled(true);
  ui_->fileLabel->setText(QStringLiteral("File: %1").arg(path_));
  setProblems(reply.value("problems").toArray());
  const QString note = after_load_note_;
  after_load_note_.clear();
  if (problems().isEmpty())
    setStatus(note + QStringLiteral("Loaded (config version %1).").arg(form_->value("version").toVariant().toString()));
  else
    setStatus(note + QStringLiteral("Loaded, but the core found %1 problem(s): fix the marked fields, then Update File.")
                         .arg(problems().size()),
              true);
  Q_EMIT configLoaded(summary());
  // The file the layout names, loaded again at start, is no change to the layout (RViz would ask
  // to save it at exit); another file is.
  if (path_changed && !startup_load_pending_)
    Q_EMIT settingsChanged();
  startup_load_pending_ = false;
}

ConfigSummary ConfigurationTab::summary() const
{
  ConfigSummary s;
  s.path = path_;
  s.package_name = package_;
  s.anchored_sensor = form_->value("anchored_sensor").toString();
  s.description_path = form_->value("description_path").toString();
  for (const QString& name : form_->sensorNames())
  {
    const QString p = "sensors." + name + ".";
    s.sensors.push_back({ name, form_->value(p + "modality").toString(), form_->value(p + "link").toString(),
                          form_->value(p + "parent_link").toString(), form_->value(p + "child_link").toString() });
  }
  s.patterns = form_->patternNames();
  return s;
}

void ConfigurationTab::onUpdateClicked()
{
  if (path_.isEmpty())
  {
    setStatus("Load a config.yml first.", true);
    return;
  }
  const QJsonObject changes = form_->changes();
  if (changes.isEmpty())
  {
    setStatus("Nothing to write: no field was edited since the file was loaded.");
    return;
  }
  live_->cancel();
  const QByteArray body = QJsonDocument(QJsonObject{ { "changes", changes } }).toJson(QJsonDocument::Compact);
  setBusy(true, QStringLiteral("Writing %1 change(s) to %2…").arg(changes.size()).arg(path_));
  tool_->start({ "save", path_ }, body, [this](const QJsonObject& r) { onSaveDone(r); });
}

void ConfigurationTab::onSaveDone(const QJsonObject& reply)
{
  setBusy(false, {});
  if (reply.value("ok").toBool())
  {
    const QString path = path_;
    setProblems({});
    after_load_note_ = QStringLiteral("Saved %1. ").arg(path);
    // The running nodes read the saved file again (or the line says which must be restarted).
    reload_->reloadAll();
    if (reply.contains("config"))
      onLoadDone(reply);  // the core answers with the file as it now is
    else
      loadFile(path);  // no config in the answer: read it back
    return;
  }
  const QJsonArray problems = reply.value("problems").toArray();
  if (!problems.isEmpty())
  {
    setProblems(problems);
    setStatus(QStringLiteral("Not saved: %1 invalid value(s) — fix the marked fields. The file was not changed.")
                  .arg(problems.size()),
              true);
  }
  else
    setStatus(QStringLiteral("Not saved: %1").arg(reply.value("error").toString("config_tool gave no reason")), true);
}

// ---------------------------------------------------------------- problems

void ConfigurationTab::setProblems(const QJsonArray& problems)
{
  form_->setProblems(problems);
  joints_page_->setProblems(problems);
  ui_->subTabs->tabBar()->setTabTextColor(ui_->subTabs->indexOf(joints_page_),
                                          joints_page_->markedRows() > 0 ? kProblemColour : QColor());
  ui_->problemsList->clear();
  for (const QJsonValue& p : problems)
  {
    const QString key = p.toObject().value("key").toString();
    const QString message = p.toObject().value("message").toString();
    auto* item = new QListWidgetItem(QStringLiteral("⚠ %1: %2").arg(key.isEmpty() ? "(file)" : key, message));
    item->setData(Qt::UserRole, key);
    item->setForeground(kProblemColour);
    ui_->problemsList->addItem(item);
  }
  ui_->problemsList->setVisible(!problems.isEmpty());
}

void ConfigurationTab::onProblemActivated()
{
  if (const QListWidgetItem* item = ui_->problemsList->currentItem())
    form_->goToKey(item->data(Qt::UserRole).toString());
}

void ConfigurationTab::setBusy(bool busy, const QString& status)
{
  ui_->loadButton->setEnabled(!busy);
  ui_->browseButton->setEnabled(!busy);
  ui_->updateButton->setEnabled(!busy && !path_.isEmpty());
  if (!status.isEmpty())
    setStatus(status);
}

void ConfigurationTab::setStatus(const QString& text, bool error)
{
  ui_->statusLabel->setText(text);
  ui_->statusLabel->setStyleSheet(error ? "color: #c62828;" : "");
}

}  // namespace atom_rviz_calibration
