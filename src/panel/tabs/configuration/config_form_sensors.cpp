// ConfigForm: frames offered from the description's links, sensors added and removed.
#include <QComboBox>
#include <QCompleter>
#include <QLineEdit>
#include <QRegularExpression>
#include <QStringListModel>

#include "atom_rviz_calibration/tabs/configuration/config_form.h"
#include "atom_rviz_calibration/tabs/configuration/config_pages.h"
#include "ui_config_general_page.h"
#include "ui_config_pattern_page.h"
#include "ui_config_sensors_page.h"

namespace atom_rviz_calibration
{
namespace
{
/** The keys of a sensor entry the form edits (and a new sensor starts with). */
const QStringList kSensorKeys = { "link", "parent_link", "child_link", "topic_name", "modality", "throttle" };
}  // namespace

void ConfigForm::setLinks(const QStringList& links)
{
  const auto* g = general_->ui();
  const auto* p = pattern_->ui();
  const auto* s = sensors_->ui();
  for (QLineEdit* edit : { g->worldLinkEdit, p->patternLinkEdit, p->patternParentLinkEdit, s->sensorLinkEdit,
                           s->sensorParentLinkEdit, s->sensorChildLinkEdit })
  {
    if (edit->completer())
    {
      if (auto* model = qobject_cast<QStringListModel*>(edit->completer()->model()))
        model->setStringList(links);  // a reload: same fields, the new description's links
      continue;
    }
    auto* completer = new QCompleter(new QStringListModel(links, edit), edit);
    completer->setCaseSensitivity(Qt::CaseInsensitive);
    completer->setFilterMode(Qt::MatchContains);
    completer->setCompletionMode(QCompleter::PopupCompletion);
    edit->setCompleter(completer);
    // A chosen link is an edit like any other.
    connect(completer, QOverload<const QString&>::of(&QCompleter::activated), edit,
            [edit](const QString& text) { Q_EMIT edit->textEdited(text); });
    const QString base = edit->property("baseToolTip").toString();
    edit->setProperty("baseToolTip", (base.isEmpty() ? QString() : base + "\n") +
                                         QStringLiteral("Type to choose one of the description's links"));
  }
  refreshMarks();  // shows the new tooltips
}

QString ConfigForm::currentSensor() const
{
  return sensor_combo_->currentText();
}

QString ConfigForm::addSensor(const QString& raw_name)
{
  const QString name = raw_name.trimmed();
  static const QRegularExpression valid(QStringLiteral("^[A-Za-z_][A-Za-z0-9_]*$"));
  if (!loaded_)
    return QStringLiteral("load a config first");
  if (!valid.match(name).hasMatch())
    return QStringLiteral("'%1' is not a sensor name: use letters, digits and _ (not first a digit)").arg(name);
  if (sensor_names_.contains(name))
    return QStringLiteral("there is a sensor '%1' already").arg(name);
  sensor_names_ << name;
  for (const QString& k : kSensorKeys)
    values_.insert(QStringLiteral("sensors.%1.%2").arg(name, k), QJsonValue(QJsonValue::Null));
  changes_.insert(QStringLiteral("sensors.%1").arg(name), QJsonObject());  // its fields follow as edits
  fillEntityCombos();
  sensor_combo_->setEnabled(true);
  sensor_combo_->setCurrentText(name);
  populateFields();
  refreshMarks();
  Q_EMIT edited(changes_.size());
  return {};
}

void ConfigForm::removeSensor(const QString& name)
{
  if (!sensor_names_.contains(name))
    return;
  sensor_names_.removeAll(name);
  const QString prefix = QStringLiteral("sensors.%1.").arg(name);
  for (const QString& key : values_.keys())
    if (key.startsWith(prefix))
      values_.remove(key);
  // The whole sensors mapping, without it: config_tool writes a mapping as given (the others keep
  // their comments), and every pending sensor edit is in it.
  QJsonObject sensors;
  for (const QString& s : sensor_names_)
  {
    QJsonObject entry;
    const QString p = QStringLiteral("sensors.%1.").arg(s);
    for (auto it = values_.constBegin(); it != values_.constEnd(); ++it)
      if (it.key().startsWith(p))
        entry.insert(it.key().mid(p.size()), it.value());
    sensors.insert(s, entry);
  }
  for (const QString& key : changes_.keys())
    if (key.startsWith("sensors."))
      changes_.remove(key);
  changes_.insert("sensors", sensors);
  for (const QString& key : problems_.keys())
    if (key.startsWith(prefix) || key == "sensors." + name)
      problems_.remove(key);
  fillEntityCombos();
  sensor_combo_->setEnabled(sensor_combo_->count() > 0);
  populateFields();
  refreshMarks();
  Q_EMIT edited(changes_.size());
}

}  // namespace atom_rviz_calibration
