// ConfigForm: frames offered from the description's links, sensors added and removed.
#include <QAction>
#include <QComboBox>
#include <QCompleter>
#include <QLineEdit>
#include <QRegularExpression>
#include <QStringListModel>
#include <QStyle>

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
    // A drop-down arrow in the field lists every link (typing filters them; any text is still allowed).
    QAction* list = edit->addAction(edit->style()->standardIcon(QStyle::SP_ArrowDown), QLineEdit::TrailingPosition);
    list->setObjectName(edit->objectName() + "_links");
    list->setToolTip("Choose one of the description's links");
    connect(list, &QAction::triggered, edit, [edit, completer]() {
      edit->setFocus();
      completer->setCompletionPrefix(QString());
      completer->complete();
    });
    const QString base = edit->property("baseToolTip").toString();
    edit->setProperty("baseToolTip", (base.isEmpty() ? QString() : base + "\n") +
                                         QStringLiteral("Type to choose one of the description's links"));
  }
  refreshMarks();  // shows the new tooltips
}

void ConfigForm::setChange(const QString& key, const QJsonValue& value)
{
  if (!loaded_)
    return;
  changes_.insert(key, value);
  Q_EMIT edited(changes_.size());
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
  added_.insert(name);
  changes_.insert(QStringLiteral("sensors.%1").arg(name), QJsonObject());  // its fields are folded in as typed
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
  for (const QString& key : changes_.keys())
    if (key.startsWith(prefix))
      changes_.remove(key);
  // One change removes it (config_tool save deletes the entry, the rest of the file as it was);
  // a sensor added since the load just goes.
  if (added_.remove(name))
    changes_.remove("sensors." + name);
  else
    changes_.insert("sensors." + name, QJsonValue(QJsonValue::Null));
  for (const QString& key : problems_.keys())
    if (key.startsWith(prefix) || key == "sensors." + name)
      problems_.remove(key);
  fillEntityCombos();
  sensor_combo_->setEnabled(sensor_combo_->count() > 0);
  populateFields();
  refreshMarks();
  Q_EMIT edited(changes_.size());
}

bool ConfigForm::foldIntoAddedSensor(const QString& key, const QJsonValue& value)
{
  const QStringList parts = key.split(QLatin1Char('.'));
  if (parts.size() != 3 || parts[0] != "sensors" || !added_.contains(parts[1]))
    return false;
  const QString entry = "sensors." + parts[1];
  QJsonObject sensor = changes_.value(entry).toObject();
  if (value.isNull())
    sensor.remove(parts[2]);
  else
    sensor.insert(parts[2], value);
  changes_.insert(entry, sensor);
  return true;
}

}  // namespace atom_rviz_calibration
