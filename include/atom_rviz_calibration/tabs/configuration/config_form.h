#pragma once

#include <QJsonArray>
#include <QJsonObject>
#include <QJsonValue>
#include <QMap>
#include <QMultiMap>
#include <QObject>
#include <QSet>
#include <QStringList>
#include <QVector>

class QComboBox;
class QTabWidget;
class QWidget;

namespace atom_rviz_calibration
{
class ConfigGeneralPage;
class ConfigPatternPage;
class ConfigSensorsPage;

/**
 * @brief The editable fields of the Configuration sub-tabs over a flat view of config.yml.
 *
 * Keys are flat ("world_link", "sensors.<name>.topic_name", …). Edits are collected as
 * key -> value (what Update File sends); problems the core reports are marked on their fields
 * (red border + tooltip), on the sensor/pattern combo entries and on the sub-tab titles.
 */
class ConfigForm : public QObject
{
  Q_OBJECT
public:
  ConfigForm(ConfigGeneralPage* general, ConfigPatternPage* pattern, ConfigSensorsPage* sensors, QTabWidget* sub_tabs,
             QObject* parent = nullptr);

  /** @brief Fill the modality, pattern type and dictionary combo boxes (config_tool schema). */
  void setSchema(const QStringList& modalities, const QStringList& pattern_types, const QStringList& dictionaries);

  /** @brief Show a freshly loaded (normalised) config; forgets pending edits. */
  void setConfig(const QJsonObject& config, const QJsonValue& version);

  /** @brief Mark @p problems ([{"key", "message"}]); an empty array clears every mark. */
  void setProblems(const QJsonArray& problems);

  /** @brief Bring the field of flat key @p key forward (its sub-tab, sensor/pattern, focus). */
  void goToKey(const QString& key);

  /** @brief Offer @p links (the robot description's links) in the frame fields as they are typed. */
  void setLinks(const QStringList& links);
  /**
   * @brief Add sensor @p name (its fields empty, for the user to fill in) as a pending change:
   * one `sensors.<name>: {link, parent_link, …}` entry holding the fields as they are typed.
   * @return "" when added, else why not (e.g. the name is taken)
   */
  QString addSensor(const QString& name);
  /**
   * @brief Remove sensor @p name as a pending change: `sensors.<name>: null` (config_tool save
   * deletes the entry); a sensor added since the load is simply dropped.
   */
  void removeSensor(const QString& name);
  /** @brief Record @p value for @p key as an edit made elsewhere (the Joints & TFs sub-tab). */
  void setChange(const QString& key, const QJsonValue& value);
  /** @brief The sensor shown in the Sensors sub-tab ("" when none). */
  QString currentSensor() const;

  const QMultiMap<QString, QString>& problems() const { return problems_; }
  const QJsonObject& changes() const { return changes_; }
  QJsonValue value(const QString& key) const { return values_.value(key); }
  QStringList sensorNames() const { return sensor_names_; }
  QStringList patternNames() const { return pattern_names_; }

Q_SIGNALS:
  /** @brief The user edited a field: @p pending edits are now waiting for Update File. */
  void edited(int pending);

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

  QString fieldKey(const Field& f) const;
  QString currentEntity(const QString& scope) const;
  void populateFields();
  void recordEdit(const Field& f, const QString& text);
  void fillEntityCombos();
  void refreshMarks();
  static void fillCombo(QComboBox* combo, const QStringList& items);
  /** @brief A field of a sensor added since the load goes into its one entry; false for any other key. */
  bool foldIntoAddedSensor(const QString& key, const QJsonValue& value);
  static QString fieldText(const QJsonValue& v);

  ConfigGeneralPage* general_;
  ConfigPatternPage* pattern_;
  ConfigSensorsPage* sensors_;
  QTabWidget* sub_tabs_;
  QComboBox* sensor_combo_;
  QComboBox* pattern_combo_;
  QVector<Field> fields_;
  QMap<QString, QJsonValue> values_;  // flat view of the normalised config (with edits applied)
  QJsonObject changes_;               // edits since the last load
  QMultiMap<QString, QString> problems_;
  QStringList sensor_names_, pattern_names_;
  QSet<QString> added_;  // sensors added since the load
  bool loaded_ = false;
  bool populating_ = false;
};

}  // namespace atom_rviz_calibration
