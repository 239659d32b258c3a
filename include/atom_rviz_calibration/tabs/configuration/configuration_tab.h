#pragma once

#include <QElapsedTimer>
#include <QJsonArray>
#include <QJsonObject>
#include <QMap>
#include <QMultiMap>
#include <QWidget>

#include <memory>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/common/panel_types.h"

namespace Ui
{
class ConfigurationTab;
}

namespace atom_rviz_calibration
{
class ConfigForm;
class ConfigJointsPage;
class ConfigToolClient;
class LiveCheck;
class NodeReload;
class PrintableTarget;

/**
 * @brief Configuration tab: load, show, edit and save config.yml (General / Calibration Pattern /
 * Sensors sub-tabs).
 *
 * The config rules live in the Python core; this tab talks to it through `config_tool`
 * (ConfigToolClient): `schema` at start (the lists of modalities, pattern types and
 * dictionaries), then `find`, `load` and `save`. Problems the core reports are marked on their
 * fields and listed; edits are checked as they are typed (LiveCheck: off the GUI thread, after a
 * short pause); Update File sends only the edited keys and the core writes nothing while any
 * value is invalid. Load File asks before it discards edits; frames are offered from the
 * description's links (`config_tool links`, when the tool has it); sensors can be added and
 * removed (pending changes like any other).
 */
class ConfigurationTab : public QWidget
{
  Q_OBJECT
public:
  explicit ConfigurationTab(QWidget* parent = nullptr);
  ~ConfigurationTab() override;

  /** @brief The config_tool runner (tests point it at a fake; the schema request follows it). */
  ConfigToolClient* configTool() { return tool_; }

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  /** @brief Load @p path directly (what Browse… does after the file dialog). */
  void loadPath(const QString& path);

  /** @brief Current problems, key -> message (for tests and the problems list). */
  const QMultiMap<QString, QString>& problems() const;
  /** @brief Edits not yet written, flat key -> value. */
  const QJsonObject& pendingChanges() const;
  const QString& configPath() const { return path_; }
  /** @brief True once `config_tool schema` answered (successfully or not). */
  bool schemaDone() const { return schema_done_; }
  /** @brief The live check of the edits (tests wait for it). */
  LiveCheck* liveCheck() { return live_; }
  ConfigForm* form() { return form_; }
  /** @brief The Joints & TFs sub-tab. */
  ConfigJointsPage* jointsPage() { return joints_page_; }
  /** @brief The running nodes asked to reload after Update File (tests wait for it). */
  NodeReload* nodeReload() { return reload_; }
  /** @brief The Printable target button's runner. */
  PrintableTarget* printableTarget() { return target_; }

Q_SIGNALS:
  /** @brief A config.yml was loaded: sensors (names, modality, frames), patterns and path. */
  void configLoaded(const atom_rviz_calibration::ConfigSummary& summary);
  /** @brief Persisted state (package, path, sub-tab) changed. */
  void settingsChanged();

private Q_SLOTS:
  void onLoadClicked();
  void onBrowseClicked();
  void onUpdateClicked();
  void onProblemActivated();
  void onAddSensorClicked();
  void onRemoveSensorClicked();

private:
  void fetchSchema();
  void onSchemaDone(const QJsonObject& reply);
  /** @brief `config_tool load PATH` (@p found: after `find`, whose time counts too). */
  void loadFile(const QString& path, bool found = false);
  void onLoadDone(const QJsonObject& reply);
  void onFindDone(const QJsonObject& reply);
  void onSaveDone(const QJsonObject& reply);
  void setProblems(const QJsonArray& problems);
  void onLiveChecked(const QJsonArray& problems);
  void fetchLinks();
  bool discardEdits(const QString& what);
  void setSensorButtonsEnabled(bool enabled);
  ConfigSummary summary() const;
  void setBusy(bool busy, const QString& status);
  void setStatus(const QString& text, bool error = false);

  std::unique_ptr<Ui::ConfigurationTab> ui_;
  ConfigToolClient* tool_;
  ConfigToolClient* schema_tool_;
  ConfigToolClient* live_tool_;
  ConfigToolClient* links_tool_;
  LiveCheck* live_;
  NodeReload* reload_;
  PrintableTarget* target_;
  QElapsedTimer load_clock_;
  ConfigForm* form_;
  ConfigJointsPage* joints_page_;
  QString path_;
  QString package_;
  QString after_load_note_;  // e.g. "Saved …" shown when the reload after a save finishes
  bool schema_done_ = false;
  bool schema_started_ = false;
  bool startup_load_ = false;  // the .rviz config names a file or package to load at start
  bool startup_load_pending_ = false;  // ... and it has not loaded yet
  bool links_wanted_ = false;  // a file loaded before the schema answered
  QMap<QString, QString> found_;  // package -> its config.yml, as `find` answered
};

}  // namespace atom_rviz_calibration
