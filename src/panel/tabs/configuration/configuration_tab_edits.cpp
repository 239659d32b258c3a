// ConfigurationTab: the edits as they are made (live check, links, sensors added and removed,
// the question before edits are discarded).
#include <QInputDialog>
#include <QJsonArray>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>

#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/configuration/config_form.h"
#include "atom_rviz_calibration/tabs/configuration/config_joints.h"
#include "atom_rviz_calibration/tabs/configuration/config_pages.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "ui_config_sensors_page.h"
#include "ui_configuration_tab.h"

namespace atom_rviz_calibration
{
bool ConfigurationTab::discardEdits(const QString& what)
{
  const int pending = form_->changes().size();
  if (pending == 0)
    return true;
  const auto answer = QMessageBox::question(
      this, "Unsaved changes",
      QStringLiteral("%1 unsaved change(s) to %2 would be lost. Discard them and %3?").arg(pending).arg(path_, what),
      QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Cancel);
  return answer == QMessageBox::Discard;
}

void ConfigurationTab::onLiveChecked(const QJsonArray& problems)
{
  const int pending = form_->changes().size();
  if (pending == 0)
    return;  // a check of edits since written or discarded
  setProblems(problems);
  if (problems.isEmpty())
    setStatus(QStringLiteral("%1 unsaved change(s), checked: valid — Update File writes them.").arg(pending));
  else
    setStatus(QStringLiteral("%1 unsaved change(s), checked: %2 problem(s), marked — fix them before Update File.")
                  .arg(pending)
                  .arg(problems.size()),
              true);
}

void ConfigurationTab::fetchLinks()
{
  links_wanted_ = false;
  links_tool_->copyCommandFrom(*tool_);
  if (links_tool_->busy())
    return;
  // The description's links for the frame fields (a config_tool without the command: free text).
  links_tool_->start({ "links", path_ }, {}, [this](const QJsonObject& r) {
    QStringList links;
    for (const QJsonValue& l : r.value("links").toArray())
      links << l.toString();
    if (r.value("ok").toBool() && !links.isEmpty())
    {
      form_->setLinks(links);
      joints_page_->setDescription(links, r.value("joints").toArray());
    }
  });
}

void ConfigurationTab::onAddSensorClicked()
{
  bool ok = false;
  const QString name = QInputDialog::getText(this, "Add sensor", "Name of the new sensor (e.g. left_camera):",
                                             QLineEdit::Normal, QString(), &ok);
  if (!ok || name.trimmed().isEmpty())
    return;
  const QString why = form_->addSensor(name);
  if (!why.isEmpty())
    setStatus(QStringLiteral("Not added: %1.").arg(why), true);
  else
    ui_->subTabs->setCurrentWidget(ui_->sensorsPage);
}

void ConfigurationTab::onRemoveSensorClicked()
{
  const QString name = form_->currentSensor();
  if (name.isEmpty())
    return;
  const auto answer = QMessageBox::question(
      this, "Remove sensor",
      QStringLiteral("Remove sensor %1 from the config? Update File writes it; datasets already collected keep it.").arg(name),
      QMessageBox::Yes | QMessageBox::No, QMessageBox::No);
  if (answer == QMessageBox::Yes)
    form_->removeSensor(name);
}

void ConfigurationTab::setSensorButtonsEnabled(bool enabled)
{
  ui_->sensorsPage->ui()->addSensorButton->setEnabled(enabled);
  ui_->sensorsPage->ui()->removeSensorButton->setEnabled(enabled && !form_->currentSensor().isEmpty());
}

}  // namespace atom_rviz_calibration
