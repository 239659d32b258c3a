#pragma once

#include <QJsonObject>
#include <QJsonValue>
#include <QMap>
#include <QMultiMap>
#include <QWidget>

#include <memory>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/panel_types.h"

class QLineEdit;
class QComboBox;

namespace Ui
{
class ConfigurationTab;
}

namespace atom_rviz_calibration
{
class ConfigToolClient;

/**
 * @brief Configuration tab: load, show, edit and save config.yml (General / Calibration Pattern /
 * Sensors sub-tabs).
 *
 * The config rules live in the Python core; this tab talks to it through `config_tool`
 * (ConfigToolClient). Problems the core reports are marked on their fields (red border +
 * tooltip) and listed; Update File sends only the edited keys and the core writes nothing while
 * any value is invalid.
 */
class ConfigurationTab : public QWidget
{
  Q_OBJECT
public:
  explicit ConfigurationTab(QWidget* parent = nullptr);
  ~ConfigurationTab() override;

  /** @brief The config_tool runner (tests point it at a fake). */
  ConfigToolClient* configTool() { return tool_; }

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  /** @brief Load @p path directly (what Browse… does after the file dialog). */
  void loadPath(const QString& path);

  /** @brief Current problems, key -> message (for tests and the problems list). */
  const QMultiMap<QString, QString>& problems() const { return problems_; }
  /** @brief Edits not yet written, flat key -> value. */
  const QJsonObject& pendingChanges() const { return changes_; }
  const QString& configPath() const { return path_; }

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
  void onEntityChanged();

private:
  enum class Kind
  {
    Text,
    Number,
    Integer,
    Bool
  };
  /** One editable field: where its value lives in the flat config ("" scope = top level). */
  struct Field
  {
    QWidget* widget;
    QString scope;   // "", "sensors" or "calibration_patterns"
    QString subkey;  // e.g. "link", "dimension.x"
    Kind kind;
  };

  void loadFile(const QString& path);
  void onLoadDone(const QJsonObject& reply);
  void onFindDone(const QJsonObject& reply);
  void onSaveDone(const QJsonObject& reply);

  QString fieldKey(const Field& f) const;
  QString currentEntity(const QString& scope) const;
  void populateFields();
  void recordEdit(const Field& f, const QString& text);
  void setProblems(const QJsonArray& problems);
  void refreshMarks();
  void setBusy(bool busy, const QString& status);
  void setStatus(const QString& text, bool error = false);
  static QString fieldText(const QJsonValue& v);

  std::unique_ptr<Ui::ConfigurationTab> ui_;
  ConfigToolClient* tool_;
  QVector<Field> fields_;
  QString path_;
  QString package_;
  QMap<QString, QJsonValue> values_;  // flat view of the normalised config (with edits applied)
  QJsonObject changes_;               // edits since the last load
  QMultiMap<QString, QString> problems_;
  QString after_load_note_;  // e.g. "Saved …" shown when the reload after a save finishes
  bool populating_ = false;
};

}  // namespace atom_rviz_calibration
