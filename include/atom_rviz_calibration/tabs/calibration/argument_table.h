#pragma once

#include <QMap>
#include <QObject>
#include <QSet>
#include <QStringList>
#include <QVector>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/common/calibrate_flags.h"

class QTableWidget;
class QTableWidgetItem;

namespace atom_rviz_calibration
{
class ValueEditor;

/**
 * @brief The Calibration tab's table of calibrate flags, built from `calibrate --describe-flags`.
 *
 * One row per flag (grouped, with a title row per group): a check box with the flag and its
 * label, and an editor per value. Required flags have no check box; the results-file flag has no
 * row (the tab passes its own). Editing a value ticks its flag. Some values are suggested from
 * the dataset and the config (-json, -gt, -ox): a suggestion turns its flag on unless the user
 * chose otherwise, and never replaces a value the user gave. Settings are saved by dest (an
 * untouched suggestion is not: it is suggested again) and survive flags that calibrate no
 * longer has; what is loaded (or pre-filled) before the flags arrive is applied when they do.
 */
class ArgumentTable : public QObject
{
  Q_OBJECT
public:
  explicit ArgumentTable(QTableWidget* table, QObject* parent = nullptr);

  /** @brief Build the rows for @p flags (applies what load(), setSensors() and setDataset() kept). */
  void setFlags(const FlagSet& flags);
  /** @brief Show @p text in place of the rows (while the flags are read, or why they could not be). */
  void showPlaceholder(const QString& text);
  bool ready() const { return ready_; }
  const FlagSet& flags() const { return flags_; }

  /** @brief Every flag's state (on, values as typed). */
  FlagStates states() const;
  /** @brief Turn flag @p dest on/off and (when @p values is not empty) set its values. */
  void setState(const QString& dest, bool on, const QStringList& values = {});
  /** @brief The argument list (after the program) with @p results_file for the results flag. */
  QStringList arguments(const QString& results_file) const;
  /** @brief Required flags still empty (e.g. "-json"). */
  QStringList missingRequired() const;
  /** @brief Names of the flags whose values are selections (always quoted when displayed). */
  QSet<QString> selectionFlags() const;
  /** @brief The editor of value @p index of flag @p dest (nullptr when there is none). */
  ValueEditor* editor(const QString& dest, int index = 0) const;

  /** @brief The config's sensors, for sensor selections. */
  void setSensors(const QStringList& sensors);
  /**
   * @brief The dataset: its path pre-fills the dataset flag, its collections the collection
   * selections, a ground truth beside it turns -gt on, and -ox is suggested beside it.
   */
  void setDataset(const QStringList& collections, const QString& dataset_path, const QString& ground_truth = {});
  /** @brief The config's robot description (its name and folder name the suggested -ox file). */
  void setDescription(const QString& description_path);
  /** @brief Where -ox is suggested: `<dataset folder>/<description name>_calibrated.<ext>` (else the description's folder). */
  QString suggestedOutput() const;
  /** @brief True while @p dest holds the value suggested here and the user has not touched it. */
  bool isSuggested(const QString& dest) const;

  /** @brief Help as HTML: every flag by group, its syntax, what it does, default, range and unit. */
  QString helpHtml() const;

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

Q_SIGNALS:
  /** @brief A flag was turned on/off or a value edited (not emitted while loading). */
  void changed();
  /** @brief The user turned a flag on/off or edited a value (not a pre-fill or a load). */
  void edited();

private:
  struct Row
  {
    int row = -1;
    QTableWidgetItem* item = nullptr;
    QVector<ValueEditor*> editors;
  };

  void addGroupRow(const QString& title);
  void addFlagRow(const Flag& flag);
  void applyState(const QString& dest, const FlagState& state);
  void applyDataset();
  void suggest(const QString& dest, const QString& value);
  void onEdited(const QString& dest);

  QTableWidget* table_;
  FlagSet flags_;
  QMap<QString, Row> rows_;  // by dest
  FlagStates pending_;       // loaded before the flags arrived
  QStringList sensors_;
  QStringList collections_;
  QString dataset_path_;
  QString ground_truth_;
  QString description_path_;
  QMap<QString, QString> auto_values_;  // dest -> the value suggested here (replaced when the dataset moves)
  QSet<QString> touched_;              // dests the user (or a loaded layout) set
  bool ready_ = false;
  bool loading_ = false;
};

}  // namespace atom_rviz_calibration
