#pragma once

#include <QObject>
#include <QString>
#include <QVector>

class QLabel;
class QPushButton;

namespace atom_rviz_calibration
{
class ConfigToolClient;

/** @brief One printable pattern as `config_tool target` wrote it. */
struct PrintedTarget
{
  QString name;  ///< the pattern's name
  QString pdf, png;
  double width_mm = 0, height_mm = 0;
  QString paper;  ///< e.g. "A3 landscape" or "larger than A0: print in pieces"
};

/**
 * @brief The Calibration Pattern sub-tab's "Printable target" button: `config_tool target PATH
 * --out <config folder>/targets` (a child process, off the GUI thread) writes every pattern of the
 * saved config as a true-scale PDF and PNG; the label lists each with its size, the paper it fits
 * and links to the files.
 */
class PrintableTarget : public QObject
{
  Q_OBJECT
public:
  PrintableTarget(QPushButton* button, QLabel* label, ConfigToolClient* command_from, QObject* parent = nullptr);

  /** @brief The saved config to draw from ("" disables the button); @p unsaved: edits are pending. */
  void setConfig(const QString& path, int unsaved);
  /** @brief The folder the targets are written to (`<config folder>/targets`). */
  QString outputFolder() const;
  /** @brief Run `config_tool target` now (what the button does). */
  void write();
  bool busy() const;
  const QVector<PrintedTarget>& targets() const { return targets_; }

Q_SIGNALS:
  /** @brief config_tool answered (@p ok: the files were written). */
  void written(bool ok);

private:
  void onReply(const class QJsonObject& reply);

  QPushButton* button_;
  QLabel* label_;
  ConfigToolClient* command_from_;
  ConfigToolClient* tool_;
  QString path_;
  int unsaved_ = 0;
  QVector<PrintedTarget> targets_;
};

}  // namespace atom_rviz_calibration
