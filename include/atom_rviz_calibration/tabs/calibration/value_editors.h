#pragma once

#include "atom_rviz_calibration/tabs/calibration/flag_editors.h"

class QLineEdit;
class QToolButton;

namespace atom_rviz_calibration
{
/** @brief @p main with a small "…" button on its right, in one widget. */
QWidget* withButton(QWidget* main, QToolButton* button);

/** @brief A line edit (string values; path values also get a "…" open/save file dialog). */
class LineEditor : public ValueEditor
{
public:
  LineEditor(const FlagValue& desc, const QString& name);
  QWidget* widget() const override { return widget_; }
  QString text() const override;
  void setText(const QString& text) override;

protected:
  QLineEdit* edit_;
  QWidget* widget_;

private:
  void chooseFile();
};

/** @brief The config's sensors as a check list in a drop-down menu; the value is "a,b". */
ValueEditor* newSensorsEditor(const FlagValue& desc, const QString& name);

/**
 * @brief A collection selection as calibrate's safe parser reads it ("0-9", "!7", "0-20 !3"),
 * with a helper menu filled from the dataset's collections; text that is no selection is marked.
 */
ValueEditor* newCollectionsEditor(const FlagValue& desc, const QString& name);

}  // namespace atom_rviz_calibration
