#pragma once

#include <QObject>
#include <QStringList>

#include "atom_rviz_calibration/common/calibrate_flags.h"

class QWidget;

namespace atom_rviz_calibration
{
/**
 * @brief The editor of one value of a calibrate flag, chosen from its type: a spin box (int,
 * float: range, unit suffix, decimals), a combo box (choice), a line edit with a "…" file dialog
 * (path), the sensor check list (selection of sensors), a selection line edit with helpers
 * (selection of collections) or a line edit (string).
 *
 * The editor lives as long as its widget (it is the widget's child). text() is the value as
 * calibrate gets it.
 */
class ValueEditor : public QObject
{
  Q_OBJECT
public:
  /**
   * @brief A new editor for @p desc (whose default is @p default_value); its widgets are named
   * after @p name ("arg_<dest>", with "_browse" / "_helper" for the buttons beside it).
   */
  static ValueEditor* create(const FlagValue& desc, const QJsonValue& default_value, const QString& name);

  /** @brief The widget to put in the table. */
  virtual QWidget* widget() const = 0;
  /** @brief The value as calibrate gets it ("" when not filled in). */
  virtual QString text() const = 0;
  /** @brief Show @p text (as text() gives it) without emitting edited(). */
  virtual void setText(const QString& text) = 0;
  /** @brief False when @p text was not accepted as is (e.g. out of range: the editor shows the nearest value). */
  virtual bool accepts(const QString& text) const;

  /** @brief The sensors of the loaded config (sensor selections only). */
  virtual void setSensors(const QStringList& sensors);
  /** @brief The dataset's collections, in order (collection selections only). */
  virtual void setCollections(const QStringList& collections);
  /** @brief The value the dataset suggests (every collection, e.g. "0-7"), or "". */
  virtual QString datasetValue() const;

  /** @brief What calibrate says of this value (type, range, unit, …). */
  const FlagValue& desc() const { return desc_; }

Q_SIGNALS:
  /** @brief The user changed the value (which turns its flag on). */
  void edited();
  /** @brief The value changed some other way (e.g. a file dialog or a test wrote it). */
  void changed();

protected:
  explicit ValueEditor(const FlagValue& desc) : desc_(desc) {}
  FlagValue desc_;
};

/** @brief "-sr --sample_residuals" -> "Sample residuals": a row label from a flag's long name. */
QString flagLabel(const Flag& flag);

/** @brief Decimals a float editor shows for @p desc (enough for its bounds, default and suggestion). */
int floatDecimals(const FlagValue& desc, const QJsonValue& default_value);

}  // namespace atom_rviz_calibration
