#include "atom_rviz_calibration/tabs/configuration/config_form.h"

#include <QComboBox>
#include <QLabel>
#include <QLineEdit>
#include <QSignalBlocker>
#include <QTabBar>
#include <QTabWidget>

#include "atom_rviz_calibration/tabs/configuration/config_pages.h"
#include "ui_config_general_page.h"
#include "ui_config_pattern_page.h"
#include "ui_config_sensors_page.h"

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

ConfigForm::ConfigForm(ConfigGeneralPage* general, ConfigPatternPage* pattern, ConfigSensorsPage* sensors,
                       QTabWidget* sub_tabs, QObject* parent)
  : QObject(parent)
  , general_(general)
  , pattern_(pattern)
  , sensors_(sensors)
  , sub_tabs_(sub_tabs)
  , sensor_combo_(sensors->ui()->sensorCombo)
  , pattern_combo_(pattern->ui()->patternCombo)
{
  const auto* g = general->ui();
  const auto* p = pattern->ui();
  const auto* s = sensors->ui();
  const QString cp = QStringLiteral("calibration_patterns");
  const QString ss = QStringLiteral("sensors");
  fields_ = {
    { g->descriptionFileEdit, "", "description_file", Kind::Text },
    { g->bagFileEdit, "", "bag_file", Kind::Text },
    { g->worldLinkEdit, "", "world_link", Kind::Text },
    { g->anchoredSensorCombo, "", "anchored_sensor", Kind::Text },
    { g->maxDurationEdit, "", "max_duration_between_msgs", Kind::Number },
    { g->packageNameEdit, "", "package_name", Kind::Text },
    { p->patternLinkEdit, cp, "link", Kind::Text },
    { p->patternParentLinkEdit, cp, "parent_link", Kind::Text },
    { p->fixedCombo, cp, "fixed", Kind::Bool },
    { p->patternTypeCombo, cp, "pattern_type", Kind::Text },
    { p->dictionaryCombo, cp, "dictionary", Kind::Text },
    { p->meshFileEdit, cp, "mesh_file", Kind::Text },
    { p->borderXEdit, cp, "border_size.x", Kind::Number },
    { p->borderYEdit, cp, "border_size.y", Kind::Number },
    { p->dimensionXEdit, cp, "dimension.x", Kind::Integer },
    { p->dimensionYEdit, cp, "dimension.y", Kind::Integer },
    { p->sizeEdit, cp, "size", Kind::Number },
    { p->innerSizeEdit, cp, "inner_size", Kind::Number },
    { s->sensorLinkEdit, ss, "link", Kind::Text },
    { s->sensorParentLinkEdit, ss, "parent_link", Kind::Text },
    { s->sensorChildLinkEdit, ss, "child_link", Kind::Text },
    { s->topicNameEdit, ss, "topic_name", Kind::Text },
    { s->modalityCombo, ss, "modality", Kind::Text },
    { s->throttleEdit, ss, "throttle", Kind::Number },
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
        connect(combo, QOverload<int>::of(&QComboBox::activated), this,
                [this, f, combo](int i) { recordEdit(f, combo->itemText(i)); });
    }
  }
  sensor_combo_->setEnabled(false);
  pattern_combo_->setEnabled(false);
  for (QComboBox* entity : { sensor_combo_, pattern_combo_ })
    connect(entity, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this]() {
      if (populating_)
        return;
      populateFields();
      refreshMarks();
    });
}

void ConfigForm::fillCombo(QComboBox* combo, const QStringList& items)
{
  const QSignalBlocker block(combo);
  const QString now = combo->currentText();
  combo->clear();
  combo->addItems(items);
  if (!now.isEmpty() && combo->findText(now) < 0)
    combo->addItem(now);  // an unexpected value is shown as is (and the core flags it)
  combo->setCurrentIndex(std::max(combo->findText(now), 0));
}

void ConfigForm::setSchema(const QStringList& modalities, const QStringList& pattern_types,
                           const QStringList& dictionaries)
{
  populating_ = true;
  fillCombo(sensors_->ui()->modalityCombo, modalities);
  fillCombo(pattern_->ui()->patternTypeCombo, pattern_types);
  fillCombo(pattern_->ui()->dictionaryCombo, dictionaries);
  populating_ = false;
  if (loaded_)
    populateFields();
}

void ConfigForm::setConfig(const QJsonObject& config, const QJsonValue& version)
{
  values_.clear();
  flatten({}, config, values_);
  if (!version.isUndefined() && !values_.contains("version"))
    values_.insert("version", version);
  changes_ = QJsonObject();
  added_.clear();
  sensor_names_ = config.value("sensors").toObject().keys();
  pattern_names_ = config.value("calibration_patterns").toObject().keys();

  fillEntityCombos();
  loaded_ = true;
  for (const Field& f : fields_)
    f.widget->setEnabled(true);
  pattern_combo_->setEnabled(pattern_combo_->count() > 0);
  sensor_combo_->setEnabled(sensor_combo_->count() > 0);
  populateFields();
}

void ConfigForm::fillEntityCombos()
{
  populating_ = true;
  const QString sensor_now = sensor_combo_->currentText();
  const QString pattern_now = pattern_combo_->currentText();
  sensor_combo_->clear();
  sensor_combo_->addItems(sensor_names_);
  pattern_combo_->clear();
  pattern_combo_->addItems(pattern_names_);
  if (sensor_combo_->findText(sensor_now) >= 0)
    sensor_combo_->setCurrentText(sensor_now);
  if (pattern_combo_->findText(pattern_now) >= 0)
    pattern_combo_->setCurrentText(pattern_now);
  QComboBox* anchored = general_->ui()->anchoredSensorCombo;
  anchored->clear();
  anchored->addItem(QString());
  anchored->addItems(sensor_names_);
  populating_ = false;
}

QString ConfigForm::currentEntity(const QString& scope) const
{
  if (scope == "sensors")
    return sensor_combo_->currentText();
  if (scope == "calibration_patterns")
    return pattern_combo_->currentText();
  return {};
}

QString ConfigForm::fieldKey(const Field& f) const
{
  if (f.scope.isEmpty())
    return f.subkey;
  return f.scope + '.' + currentEntity(f.scope) + '.' + f.subkey;
}

QString ConfigForm::fieldText(const QJsonValue& v)
{
  if (v.isBool())
    return v.toBool() ? "true" : "false";
  if (v.isDouble())
    return QString::number(v.toDouble(), 'g', 10);
  if (v.isNull() || v.isUndefined())
    return {};
  return v.toString();
}

void ConfigForm::populateFields()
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
  general_->ui()->versionLabel->setText(fieldText(values_.value("version")));
  populating_ = false;
}

void ConfigForm::recordEdit(const Field& f, const QString& text)
{
  if (populating_ || !loaded_ || (!f.scope.isEmpty() && currentEntity(f.scope).isEmpty()))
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
  if (!foldIntoAddedSensor(key, value))  // a new sensor is sent as one entry
    changes_.insert(key, value);
  // The field's old problem no longer holds for the new value: unmark it now (the check that
  // follows marks it again if the core still finds it wrong).
  if (problems_.remove(key) > 0)
    refreshMarks();
  Q_EMIT edited(changes_.size());
}

void ConfigForm::setProblems(const QJsonArray& problems)
{
  problems_.clear();
  for (const QJsonValue& p : problems)
    problems_.insert(p.toObject().value("key").toString(), p.toObject().value("message").toString());
  refreshMarks();
}

void ConfigForm::refreshMarks()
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
  for (QComboBox* combo : { sensor_combo_, pattern_combo_ })
  {
    const QString scope = combo == sensor_combo_ ? "sensors" : "calibration_patterns";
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
    QWidget* page = combo == sensor_combo_ ? static_cast<QWidget*>(sensors_) : static_cast<QWidget*>(pattern_);
    sub_tabs_->tabBar()->setTabTextColor(sub_tabs_->indexOf(page), any ? kProblemColour : QColor());
  }
  bool general_bad = false;
  for (const Field& f : fields_)
    general_bad = general_bad || (f.scope.isEmpty() && f.widget->property("invalid").toBool());
  sub_tabs_->tabBar()->setTabTextColor(sub_tabs_->indexOf(general_), general_bad ? kProblemColour : QColor());
}

void ConfigForm::goToKey(const QString& key)
{
  const QStringList parts = key.split('.');
  if (parts.isEmpty())
    return;
  QComboBox* entity_combo = nullptr;
  QString subkey = parts.join('.');
  if (parts[0] == "sensors")
  {
    sub_tabs_->setCurrentWidget(sensors_);
    entity_combo = sensor_combo_;
  }
  else if (parts[0] == "calibration_patterns")
  {
    sub_tabs_->setCurrentWidget(pattern_);
    entity_combo = pattern_combo_;
  }
  else
    sub_tabs_->setCurrentWidget(general_);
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

}  // namespace atom_rviz_calibration
