#include "atom_rviz_calibration/configuration_tab.h"

#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QLineEdit>
#include <QTimer>

#include "atom_rviz_calibration/config_tool_client.h"
#include "ui_configuration_tab.h"

namespace atom_rviz_calibration
{
namespace
{
const char* kInvalidStyle = "border: 2px solid #d9534f; border-radius: 3px;";
const QColor kProblemColour(0xc6, 0x28, 0x28);

void flatten(const QString& prefix, const QJsonObject& obj, QMap<QString, QJsonValue>& out)
{
  for (auto it = obj.begin(); it != obj.end(); ++it)
  {
    const QString key = prefix.isEmpty() ? it.key() : prefix + QLatin1Char('.') + it.key();
    if (it.value().isObject())
      flatten(key, it.value().toObject(), out);
    else
      out.insert(key, it.value());
  }
}
}  // namespace

ConfigurationTab::ConfigurationTab(QWidget* parent)
  : QWidget(parent), ui_(std::make_unique<Ui::ConfigurationTab>()), tool_(new ConfigToolClient(this))
{
  ui_->setupUi(this);
  ui_->problemsList->hide();

  fields_ = {
    { ui_->descriptionFileEdit, "", "description_file", Kind::Text },
    { ui_->bagFileEdit, "", "bag_file", Kind::Text },
    { ui_->worldLinkEdit, "", "world_link", Kind::Text },
    { ui_->anchoredSensorCombo, "", "anchored_sensor", Kind::Text },
    { ui_->maxDurationEdit, "", "max_duration_between_msgs", Kind::Number },
    { ui_->packageNameEdit, "", "package_name", Kind::Text },
    { ui_->patternLinkEdit, "calibration_patterns", "link", Kind::Text },
    { ui_->patternParentLinkEdit, "calibration_patterns", "parent_link", Kind::Text },
    { ui_->fixedCombo, "calibration_patterns", "fixed", Kind::Bool },
    { ui_->patternTypeCombo, "calibration_patterns", "pattern_type", Kind::Text },
    { ui_->dictionaryCombo, "calibration_patterns", "dictionary", Kind::Text },
    { ui_->meshFileEdit, "calibration_patterns", "mesh_file", Kind::Text },
    { ui_->borderXEdit, "calibration_patterns", "border_size.x", Kind::Number },
    { ui_->borderYEdit, "calibration_patterns", "border_size.y", Kind::Number },
    { ui_->dimensionXEdit, "calibration_patterns", "dimension.x", Kind::Integer },
    { ui_->dimensionYEdit, "calibration_patterns", "dimension.y", Kind::Integer },
    { ui_->sizeEdit, "calibration_patterns", "size", Kind::Number },
    { ui_->innerSizeEdit, "calibration_patterns", "inner_size", Kind::Number },
    { ui_->sensorLinkEdit, "sensors", "link", Kind::Text },
    { ui_->sensorParentLinkEdit, "sensors", "parent_link", Kind::Text },
    { ui_->sensorChildLinkEdit, "sensors", "child_link", Kind::Text },
    { ui_->topicNameEdit, "sensors", "topic_name", Kind::Text },
    { ui_->modalityCombo, "sensors", "modality", Kind::Text },
    { ui_->throttleEdit, "sensors", "throttle", Kind::Number },
  };
  for (const Field& f : fields_)
  {
    f.widget->setProperty("baseToolTip", f.widget->toolTip());
    f.widget->setEnabled(false);
    if (auto* edit = qobject_cast<QLineEdit*>(f.widget))
      connect(edit, &QLineEdit::textEdited, this, [this, f](const QString& t) { recordEdit(f, t); });
    else if (auto* combo = qobject_cast<QComboBox*>(f.widget))
    {
      if (combo->isEditable())
        connect(combo, &QComboBox::currentTextChanged, this, [this, f](const QString& t) { recordEdit(f, t); });
      else
        connect(combo, &QComboBox::textActivated, this, [this, f](const QString& t) { recordEdit(f, t); });
    }
  }
  ui_->patternCombo->setEnabled(false);
  ui_->sensorCombo->setEnabled(false);
  ui_->updateButton->setEnabled(false);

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
  connect(ui_->patternCombo, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          &ConfigurationTab::onEntityChanged);
  connect(ui_->sensorCombo, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          &ConfigurationTab::onEntityChanged);
  connect(ui_->subTabs, &QTabWidget::currentChanged, this, &ConfigurationTab::settingsChanged);
}

ConfigurationTab::~ConfigurationTab() = default;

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
  if (config.mapGetString("Config File", &path) && !path.isEmpty())
    QTimer::singleShot(0, this, [this, path]() { loadFile(path); });
  else if (!package_.isEmpty())
    QTimer::singleShot(0, this, &ConfigurationTab::onLoadClicked);
}

void ConfigurationTab::loadPath(const QString& path)
{
  loadFile(path);
}

void ConfigurationTab::onLoadClicked()
{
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
    Q_EMIT settingsChanged();
  }
  setBusy(true, QStringLiteral("Looking for package '%1'…").arg(package));
  tool_->start({ "find", package }, {}, [this](const QJsonObject& r) { onFindDone(r); });
}

void ConfigurationTab::onFindDone(const QJsonObject& reply)
{
  setBusy(false, {});
  if (!reply.value("ok").toBool())
  {
    setStatus(reply.value("error").toString("config_tool gave no reason"), true);
    return;
  }
  loadFile(reply.value("path").toString());
}

void ConfigurationTab::onBrowseClicked()
{
  const QString start = path_.isEmpty() ? QString() : QFileInfo(path_).absolutePath();
  const QString file =
      QFileDialog::getOpenFileName(this, "Open calibration config", start, "Calibration config (*.yml *.yaml);;All files (*)");
  if (!file.isEmpty())
    loadFile(file);
}

void ConfigurationTab::loadFile(const QString& path)
{
  if (tool_->busy())
    return;
  setBusy(true, QStringLiteral("Loading %1…").arg(path));
  tool_->start({ "load", path }, {}, [this](const QJsonObject& r) { onLoadDone(r); });
}

void ConfigurationTab::onLoadDone(const QJsonObject& reply)
{
  setBusy(false, {});
  if (!reply.value("ok").toBool())
  {
    after_load_note_.clear();
    setStatus(reply.value("error").toString("config_tool gave no reason"), true);
    return;
  }
  const QString path = reply.value("path").toString();
  const bool path_changed = path != path_;
  path_ = path;
  const QJsonObject config = reply.value("config").toObject();
  values_.clear();
  flatten({}, config, values_);
  if (reply.contains("version") && !values_.contains("version"))
    values_.insert("version", reply.value("version"));
  changes_ = QJsonObject();

  populating_ = true;
  const QString sensor_now = ui_->sensorCombo->currentText();
  const QString pattern_now = ui_->patternCombo->currentText();
  ui_->sensorCombo->clear();
  ui_->sensorCombo->addItems(config.value("sensors").toObject().keys());
  ui_->patternCombo->clear();
  ui_->patternCombo->addItems(config.value("calibration_patterns").toObject().keys());
  if (ui_->sensorCombo->findText(sensor_now) >= 0)
    ui_->sensorCombo->setCurrentText(sensor_now);
  if (ui_->patternCombo->findText(pattern_now) >= 0)
    ui_->patternCombo->setCurrentText(pattern_now);
  ui_->anchoredSensorCombo->clear();
  ui_->anchoredSensorCombo->addItem(QString());
  ui_->anchoredSensorCombo->addItems(config.value("sensors").toObject().keys());
  populating_ = false;

  for (const Field& f : fields_)
    f.widget->setEnabled(true);
  ui_->patternCombo->setEnabled(ui_->patternCombo->count() > 0);
  ui_->sensorCombo->setEnabled(ui_->sensorCombo->count() > 0);
  ui_->updateButton->setEnabled(true);
  ui_->fileLabel->setText(QStringLiteral("File: %1").arg(path_));
  populateFields();
  setProblems(reply.value("problems").toArray());
  const QString note = after_load_note_;
  after_load_note_.clear();
  if (problems_.isEmpty())
    setStatus(note + QStringLiteral("Loaded (config version %1).").arg(values_.value("version").toVariant().toString()));
  else
    setStatus(note + QStringLiteral("Loaded, but the core found %1 problem(s): fix the marked fields, then Update File.")
                         .arg(problems_.size()),
              true);

  ConfigSummary summary;
  summary.path = path_;
  summary.package_name = package_;
  summary.anchored_sensor = values_.value("anchored_sensor").toString();
  for (const QString& name : config.value("sensors").toObject().keys())
  {
    const QString p = "sensors." + name + ".";
    summary.sensors.push_back({ name, values_.value(p + "modality").toString(), values_.value(p + "link").toString(),
                                values_.value(p + "parent_link").toString(), values_.value(p + "child_link").toString() });
  }
  summary.patterns = config.value("calibration_patterns").toObject().keys();
  Q_EMIT configLoaded(summary);
  if (path_changed)
    Q_EMIT settingsChanged();
}

void ConfigurationTab::onUpdateClicked()
{
  if (path_.isEmpty())
  {
    setStatus("Load a config.yml first.", true);
    return;
  }
  if (changes_.isEmpty())
  {
    setStatus("Nothing to write: no field was edited since the file was loaded.");
    return;
  }
  const QByteArray body = QJsonDocument(QJsonObject{ { "changes", changes_ } }).toJson(QJsonDocument::Compact);
  setBusy(true, QStringLiteral("Writing %1 change(s) to %2…").arg(changes_.size()).arg(path_));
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
    if (reply.contains("config"))
      onLoadDone(reply);  // the core answers with the file as it now is
    else
      loadFile(path);  // older tools: read it back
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

QString ConfigurationTab::currentEntity(const QString& scope) const
{
  if (scope == "sensors")
    return ui_->sensorCombo->currentText();
  if (scope == "calibration_patterns")
    return ui_->patternCombo->currentText();
  return {};
}

QString ConfigurationTab::fieldKey(const Field& f) const
{
  if (f.scope.isEmpty())
    return f.subkey;
  return f.scope + '.' + currentEntity(f.scope) + '.' + f.subkey;
}

QString ConfigurationTab::fieldText(const QJsonValue& v)
{
  if (v.isBool())
    return v.toBool() ? "true" : "false";
  if (v.isDouble())
    return QString::number(v.toDouble(), 'g', 10);
  if (v.isNull() || v.isUndefined())
    return {};
  return v.toString();
}

void ConfigurationTab::populateFields()
{
  populating_ = true;
  for (const Field& f : fields_)
  {
    const bool has_entity = f.scope.isEmpty() || !currentEntity(f.scope).isEmpty();
    const QString text = has_entity ? fieldText(values_.value(fieldKey(f))) : QString();
    if (auto* edit = qobject_cast<QLineEdit*>(f.widget))
      edit->setText(text);
    else if (auto* combo = qobject_cast<QComboBox*>(f.widget))
    {
      if (combo->isEditable())
        combo->setCurrentText(text);
      else
      {
        int i = combo->findText(text);
        if (i < 0 && !text.isEmpty())
        {
          combo->addItem(text);  // an unexpected value is shown as is (and the core flags it)
          i = combo->count() - 1;
        }
        combo->setCurrentIndex(std::max(i, 0));
      }
    }
    if (!f.scope.isEmpty())
      f.widget->setEnabled(has_entity);
  }
  ui_->versionLabel->setText(fieldText(values_.value("version")));
  populating_ = false;
}

void ConfigurationTab::recordEdit(const Field& f, const QString& text)
{
  if (populating_ || path_.isEmpty() || (!f.scope.isEmpty() && currentEntity(f.scope).isEmpty()))
    return;
  const QString t = text.trimmed();
  QJsonValue value(t);
  bool ok = false;
  switch (f.kind)
  {
    case Kind::Text:
      if (t.isEmpty())
        value = QJsonValue(QJsonValue::Null);  // "none" (the core says whether that is allowed)
      break;
    case Kind::Bool:
      value = (t == "true");
      break;
    case Kind::Number:
    {
      const double d = t.toDouble(&ok);
      value = t.isEmpty() ? QJsonValue(QJsonValue::Null) : ok ? QJsonValue(d) : QJsonValue(t);
      break;
    }
    case Kind::Integer:
    {
      const int i = t.toInt(&ok);
      value = t.isEmpty() ? QJsonValue(QJsonValue::Null) : ok ? QJsonValue(i) : QJsonValue(t);
      break;
    }
  }
  const QString key = fieldKey(f);
  values_.insert(key, value);
  changes_.insert(key, value);
  setStatus(QStringLiteral("%1 unsaved change(s) — Update File writes them.").arg(changes_.size()));
}

void ConfigurationTab::onEntityChanged()
{
  if (populating_)
    return;
  populateFields();
  refreshMarks();
}

void ConfigurationTab::setProblems(const QJsonArray& problems)
{
  problems_.clear();
  ui_->problemsList->clear();
  for (const QJsonValue& p : problems)
  {
    const QString key = p.toObject().value("key").toString();
    const QString message = p.toObject().value("message").toString();
    problems_.insert(key, message);
    auto* item = new QListWidgetItem(QStringLiteral("⚠ %1: %2").arg(key.isEmpty() ? "(file)" : key, message));
    item->setData(Qt::UserRole, key);
    item->setForeground(kProblemColour);
    ui_->problemsList->addItem(item);
  }
  ui_->problemsList->setVisible(!problems_.isEmpty());
  refreshMarks();
}

void ConfigurationTab::refreshMarks()
{
  for (const Field& f : fields_)
  {
    const QString key = fieldKey(f);
    QStringList messages;
    for (auto it = problems_.begin(); it != problems_.end(); ++it)
      if (!it.key().isEmpty() && (key == it.key() || key.startsWith(it.key() + '.')))
        messages << it.value();
    f.widget->setStyleSheet(messages.isEmpty() ? QString() : QString(kInvalidStyle));
    f.widget->setToolTip(messages.isEmpty() ? f.widget->property("baseToolTip").toString() : messages.join('\n'));
    f.widget->setProperty("invalid", !messages.isEmpty());
  }
  // Entities (sensors, patterns) with a problem anywhere below them are red in their combo box.
  for (auto* combo : { ui_->sensorCombo, ui_->patternCombo })
  {
    const QString scope = combo == ui_->sensorCombo ? "sensors" : "calibration_patterns";
    bool any = false;
    for (int i = 0; i < combo->count(); ++i)
    {
      const QString prefix = scope + '.' + combo->itemText(i);
      bool bad = false;
      for (auto it = problems_.begin(); it != problems_.end() && !bad; ++it)
        bad = it.key() == prefix || it.key().startsWith(prefix + '.') || it.key() == scope;
      combo->setItemData(i, bad ? QVariant(kProblemColour) : QVariant(), Qt::ForegroundRole);
      any = any || bad;
    }
    const int tab = combo == ui_->sensorCombo ? ui_->subTabs->indexOf(ui_->sensorsPage) : ui_->subTabs->indexOf(ui_->patternPage);
    ui_->subTabs->tabBar()->setTabTextColor(tab, any ? kProblemColour : QColor());
  }
  bool general_bad = false;
  for (const Field& f : fields_)
    general_bad = general_bad || (f.scope.isEmpty() && f.widget->property("invalid").toBool());
  ui_->subTabs->tabBar()->setTabTextColor(ui_->subTabs->indexOf(ui_->generalPage), general_bad ? kProblemColour : QColor());
}

void ConfigurationTab::onProblemActivated()
{
  const QListWidgetItem* item = ui_->problemsList->currentItem();
  if (!item)
    return;
  const QStringList parts = item->data(Qt::UserRole).toString().split('.');
  if (parts.isEmpty())
    return;
  QComboBox* entity_combo = nullptr;
  QString subkey = parts.join('.');
  if (parts[0] == "sensors")
  {
    ui_->subTabs->setCurrentWidget(ui_->sensorsPage);
    entity_combo = ui_->sensorCombo;
  }
  else if (parts[0] == "calibration_patterns")
  {
    ui_->subTabs->setCurrentWidget(ui_->patternPage);
    entity_combo = ui_->patternCombo;
  }
  else
    ui_->subTabs->setCurrentWidget(ui_->generalPage);
  if (entity_combo && parts.size() > 1)
  {
    entity_combo->setCurrentText(parts[1]);
    subkey = parts.mid(2).join('.');
  }
  for (const Field& f : fields_)
    if ((f.scope.isEmpty() == !entity_combo) && (f.subkey == subkey || f.subkey.startsWith(subkey + '.')))
    {
      f.widget->setFocus();
      break;
    }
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
