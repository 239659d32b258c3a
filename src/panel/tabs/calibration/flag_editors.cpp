#include "atom_rviz_calibration/tabs/calibration/flag_editors.h"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QToolButton>

#include <climits>
#include <cmath>

#include "atom_rviz_calibration/common/qt_compat.h"
#include "atom_rviz_calibration/tabs/calibration/value_editors.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr double kUnboundedFloat = 1e6;

QString suffixOf(const FlagValue& desc)
{
  return desc.unit.isEmpty() ? QString() : QLatin1Char(' ') + desc.unit;
}

class IntEditor : public ValueEditor
{
public:
  IntEditor(const FlagValue& desc, const QString& name) : ValueEditor(desc), spin_(new QSpinBox)
  {
    spin_->setObjectName(name);
    const int lo = desc.has_min ? static_cast<int>(std::ceil(desc.min)) + (desc.min_exclusive ? 1 : 0) : -INT_MAX;
    const int hi = desc.has_max ? static_cast<int>(std::floor(desc.max)) - (desc.max_exclusive ? 1 : 0) : INT_MAX;
    spin_->setRange(lo, hi);
    spin_->setSuffix(suffixOf(desc));
    spin_->setKeyboardTracking(false);
    setParent(spin_);
    connect(spin_, QOverload<int>::of(&QSpinBox::valueChanged), this, &ValueEditor::edited);
  }
  QWidget* widget() const override { return spin_; }
  QString text() const override { return QString::number(spin_->value()); }
  void setText(const QString& text) override
  {
    const QSignalBlocker block(spin_);
    spin_->setValue(text.trimmed().toInt());
  }
  bool accepts(const QString& text) const override
  {
    bool ok = false;
    const qlonglong v = text.trimmed().toLongLong(&ok);
    return ok && v >= spin_->minimum() && v <= spin_->maximum();
  }

private:
  QSpinBox* spin_;
};

class FloatEditor : public ValueEditor
{
public:
  FloatEditor(const FlagValue& desc, const QJsonValue& default_value, const QString& name)
    : ValueEditor(desc), spin_(new QDoubleSpinBox)
  {
    spin_->setObjectName(name);
    const int decimals = floatDecimals(desc, default_value);
    const double tick = std::pow(10.0, -decimals);
    spin_->setDecimals(decimals);
    spin_->setRange(desc.has_min ? desc.min + (desc.min_exclusive ? tick : 0.0) : -kUnboundedFloat,
                    desc.has_max ? desc.max - (desc.max_exclusive ? tick : 0.0) : kUnboundedFloat);
    spin_->setSingleStep(decimals >= 2 ? tick * 10 : 1.0);
    spin_->setSuffix(suffixOf(desc));
    spin_->setKeyboardTracking(false);
    setParent(spin_);
    connect(spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &ValueEditor::edited);
  }
  QWidget* widget() const override { return spin_; }
  QString text() const override { return QString::number(spin_->value(), 'g', 12); }
  void setText(const QString& text) override
  {
    const QSignalBlocker block(spin_);
    spin_->setValue(text.trimmed().toDouble());
  }
  bool accepts(const QString& text) const override
  {
    bool ok = false;
    const double v = text.trimmed().toDouble(&ok);
    const double half_tick = 0.5 * std::pow(10.0, -spin_->decimals());
    return ok && v >= spin_->minimum() - half_tick && v <= spin_->maximum() + half_tick &&
           std::abs(spin_->valueFromText(spin_->textFromValue(v)) - v) <= half_tick;
  }

private:
  QDoubleSpinBox* spin_;
};

class ChoiceEditor : public ValueEditor
{
public:
  ChoiceEditor(const FlagValue& desc, const QString& name) : ValueEditor(desc), combo_(new QComboBox)
  {
    combo_->setObjectName(name);
    combo_->addItems(desc.choices);
    setParent(combo_);
    connect(combo_, QOverload<int>::of(&QComboBox::activated), this, &ValueEditor::edited);
  }
  QWidget* widget() const override { return combo_; }
  QString text() const override { return combo_->currentText(); }
  void setText(const QString& text) override
  {
    const QSignalBlocker block(combo_);
    const int i = combo_->findText(text.trimmed());
    if (i >= 0)
      combo_->setCurrentIndex(i);
  }
  bool accepts(const QString& text) const override { return desc_.choices.contains(text.trimmed()); }

private:
  QComboBox* combo_;
};


}  // namespace

QWidget* withButton(QWidget* main, QToolButton* button)
{
  auto* w = new QWidget;
  auto* lay = new QHBoxLayout(w);
  lay->setContentsMargins(2, 0, 2, 0);
  lay->setSpacing(4);
  lay->addWidget(main, 1);
  lay->addWidget(button, 0);
  return w;
}

LineEditor::LineEditor(const FlagValue& desc, const QString& name) : ValueEditor(desc), edit_(new QLineEdit)
{
  edit_->setObjectName(name);
  if (!desc.metavar.isEmpty())
    edit_->setPlaceholderText(desc.metavar);
  connect(edit_, &QLineEdit::textEdited, this, &ValueEditor::edited);
  connect(edit_, &QLineEdit::textChanged, this, &ValueEditor::changed);
  if (desc.type == "path")
  {
    auto* browse = new QToolButton;
    browse->setObjectName(name + "_browse");
    browse->setText(QStringLiteral("…"));
    browse->setToolTip(desc.path_mode == "save" ? "Choose where to write it" : "Choose the file");
    widget_ = withButton(edit_, browse);
    connect(browse, &QToolButton::clicked, this, &LineEditor::chooseFile);
  }
  else
    widget_ = edit_;
  setParent(widget_);
}

QString LineEditor::text() const
{
  return edit_->text().trimmed();
}

void LineEditor::setText(const QString& text)
{
  const QSignalBlocker block(edit_);
  edit_->setText(text);
}

void LineEditor::chooseFile()
{
  const QString title = QStringLiteral("%1 for calibrate").arg(desc_.metavar.isEmpty() ? "File" : desc_.metavar);
  const QString filter = desc_.file_filter.isEmpty() ? QStringLiteral("All files (*)") : desc_.file_filter;
  const QString f = desc_.path_mode == "save" ? QFileDialog::getSaveFileName(widget_, title, edit_->text(), filter)
                                              : QFileDialog::getOpenFileName(widget_, title, edit_->text(), filter);
  if (f.isEmpty())
    return;
  edit_->setText(f);
  Q_EMIT edited();
}

bool ValueEditor::accepts(const QString&) const
{
  return true;
}

void ValueEditor::setSensors(const QStringList&)
{
}

void ValueEditor::setCollections(const QStringList&)
{
}

QString ValueEditor::datasetValue() const
{
  return {};
}

ValueEditor* ValueEditor::create(const FlagValue& desc, const QJsonValue& default_value, const QString& name)
{
  if (desc.type == "int")
    return new IntEditor(desc, name);
  if (desc.type == "float")
    return new FloatEditor(desc, default_value, name);
  if (desc.type == "choice")
    return new ChoiceEditor(desc, name);
  if (desc.type == "selection" && desc.selects == "sensors")
    return newSensorsEditor(desc, name);
  if (desc.type == "selection" && desc.selects == "collections")
    return newCollectionsEditor(desc, name);
  return new LineEditor(desc, name);  // path (with its file dialog), string, anything else as text
}

QString flagLabel(const Flag& flag)
{
  QString words = flag.long_name;
  while (words.startsWith(QLatin1Char('-')))
    words.remove(0, 1);
  if (words.isEmpty())
    words = flag.dest;
  QStringList parts = words.split(QLatin1Char('_'), kSkipEmptyParts);
  for (QString& w : parts)
  {
    if (w == "json" || w == "rgb")
      w = w.toUpper();
    else if (w == "lidar")
      w = QStringLiteral("LiDAR");
  }
  words = parts.join(QLatin1Char(' '));
  if (!words.isEmpty())
    words[0] = words[0].toUpper();
  return words;
}

int floatDecimals(const FlagValue& desc, const QJsonValue& default_value)
{
  int decimals = 2;
  auto need = [&decimals](const QJsonValue& v) {
    if (!v.isDouble())
      return;
    QString fixed = QString::number(v.toDouble(), 'f', 6);  // six decimals, then drop trailing zeros
    int d = 6;
    while (d > 0 && fixed.endsWith(QLatin1Char('0')))
    {
      fixed.chop(1);
      --d;
    }
    decimals = std::max(decimals, d);
  };
  need(desc.suggested);
  need(default_value);
  if (desc.has_min)
    need(QJsonValue(desc.min));
  if (desc.has_max)
    need(QJsonValue(desc.max));
  if (desc.unit == "m" || desc.unit == "rad")
    decimals = std::max(decimals, 3);
  return std::min(decimals, 6);
}

}  // namespace atom_rviz_calibration
