#pragma once

#include <QJsonArray>
#include <QJsonObject>
#include <QMultiMap>
#include <QStringList>
#include <QWidget>

class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace atom_rviz_calibration
{
/**
 * @brief The Configuration tab's "Joints & TFs" sub-tab: `joints` (the parameters to calibrate
 * of each listed joint: origin_x … origin_yaw, position_bias) and `additional_tfs` (name →
 * parent_link, child_link).
 *
 * Joints are chosen from the description's joints (`config_tool links`; free text too), the
 * parameters from a check list, the links with completion from the description's links. Any edit
 * replaces the whole `joints` or `additional_tfs` mapping (config_tool save edits it in place:
 * an entry left out is removed, the others keep their comments); problems the core reports on
 * these keys mark their rows.
 */
class ConfigJointsPage : public QWidget
{
  Q_OBJECT
public:
  /** The parameters a joint can have calibrated, in the order the config lists them. */
  static const QStringList& jointParameters();

  explicit ConfigJointsPage(QWidget* parent = nullptr);

  /** @brief Show the loaded config's `joints` and `additional_tfs` (edits are forgotten). */
  void setConfig(const QJsonObject& joints, const QJsonObject& additional_tfs);
  /** @brief The description's links (frame completion) and joints ([{name, parent, child, type}]). */
  void setDescription(const QStringList& links, const QJsonArray& joints);
  /** @brief Mark the rows the core found wrong ([{"key", "message"}]). */
  void setProblems(const QJsonArray& problems);

  /** @brief Add joint @p name with @p params; "" when added, else why not. */
  QString addJoint(const QString& name, const QStringList& params = { "position_bias" });
  /** @brief Add additional transform @p name; "" when added, else why not. */
  QString addTransform(const QString& name, const QString& parent_link = {}, const QString& child_link = {});
  /** @brief Remove the selected joint / transform row. */
  void removeSelectedJoint();
  void removeSelectedTransform();
  /** @brief Tick or untick parameter @p param of joint @p joint (what its check list does). */
  void setParameter(const QString& joint, const QString& param, bool on);

  QJsonObject joints() const;
  QJsonObject additionalTfs() const;
  /** @brief Number of rows marked by the last problems. */
  int markedRows() const;

Q_SIGNALS:
  /** @brief The user changed @p key ("joints" or "additional_tfs") to @p value (the whole mapping). */
  void edited(const QString& key, const QJsonValue& value);

private:
  void addJointRow(const QString& name, const QStringList& params);
  void addTransformRow(const QString& name, const QString& parent, const QString& child);
  void refreshJointButton(int row);
  void emitJoints();
  void emitTransforms();
  void markRows(QTableWidget* table, const QString& scope);
  QWidget* frameEdit(const QString& text, const QString& name);

  QTableWidget* joints_;
  QTableWidget* tfs_;
  QComboBox* joint_name_;
  QPushButton* add_joint_;
  QPushButton* remove_joint_;
  QPushButton* add_tf_;
  QPushButton* remove_tf_;
  QLabel* note_;
  QStringList links_;
  QMultiMap<QString, QString> problems_;
  bool loading_ = false;
};

}  // namespace atom_rviz_calibration
