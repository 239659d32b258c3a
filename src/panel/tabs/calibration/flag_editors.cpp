#include "atom_rviz_calibration/tabs/calibration/flag_editors.h"

#include <QAction>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QMenu>
#include <QRegularExpression>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QToolButton>

#include <climits>
#include <cmath>

#include "atom_rviz_calibration/common/qt_compat.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr double kUnboundedFloat = 1e6;
const char* kInvalidStyle = "border: 2px solid #d9534f; border-radius: 3px;";

QString suffixOf(const FlagValue& spec)
{
  return spec.unit.isEmpty() ? QString() : QLatin1Char(' ') + spec.unit;
}

/** A line edit (or other main widget) with a small "…" button on its right. */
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

class IntEditor : public ValueEditor
{
public:
  IntEditor(const FlagValue& spec, const QString& name) : ValueEditor(spec), spin_(new QSpinBox)
  {
    spin_->setObjectName(name);
    const int lo = spec.has_min ? static_cast<int>(std::ceil(spec.min)) + (spec.min_exclusive ? 1 : 0) : -INT_MAX;
    const int hi = spec.has_max ? static_cast<int>(std::floor(spec.max)) - (spec.max_exclusive ? 1 : 0) : INT_MAX;
    spin_->setRange(lo, hi);
    spin_->setSuffix(suffixOf(spec));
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
  FloatEditor(const FlagValue& spec, const QJsonValue& default_value, const QString& name)
    : ValueEditor(spec), spin_(new QDoubleSpinBox)
  {
    spin_->setObjectName(name);
    const int decimals = floatDecimals(spec, default_value);
    const double tick = std::pow(10.0, -decimals);
    spin_->setDecimals(decimals);
    spin_->setRange(spec.has_min ? spec.min + (spec.min_exclusive ? tick : 0.0) : -kUnboundedFloat,
                    spec.has_max ? spec.max - (spec.max_exclusive ? tick : 0.0) : kUnboundedFloat);
    spin_->setSingleStep(decimals >= 2 ? tick * 10 : 1.0);
    spin_->setSuffix(suffixOf(spec));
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
  ChoiceEditor(const FlagValue& spec, const QString& name) : ValueEditor(spec), combo_(new QComboBox)
  {
    combo_->setObjectName(name);
    combo_->addItems(spec.choices);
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
  bool accepts(const QString& text) const override { return spec_.choices.contains(text.trimmed()); }

private:
  QComboBox* combo_;
};

class LineEditor : public ValueEditor
{
public:
  LineEditor(const FlagValue& spec, const QString& name) : ValueEditor(spec), edit_(new QLineEdit)
  {
    edit_->setObjectName(name);
    if (!spec.metavar.isEmpty())
      edit_->setPlaceholderText(spec.metavar);
    connect(edit_, &QLineEdit::textEdited, this, &ValueEditor::edited);
    if (spec.type == "path")
    {
      auto* browse = new QToolButton;
      browse->setObjectName(name + "_browse");
      browse->setText(QStringLiteral("…"));
      browse->setToolTip(spec.path_mode == "save" ? "Choose where to write it" : "Choose the file");
      widget_ = withButton(edit_, browse);
      connect(browse, &QToolButton::clicked, this, [this]() { chooseFile(); });
    }
    else
      widget_ = edit_;
    setParent(widget_);
  }
  QWidget* widget() const override { return widget_; }
  QString text() const override { return edit_->text().trimmed(); }
  void setText(const QString& text) override
  {
    const QSignalBlocker block(edit_);
    edit_->setText(text);
  }

protected:
  QLineEdit* edit_;
  QWidget* widget_;

private:
  void chooseFile()
  {
    const QString title = QStringLiteral("%1 for calibrate").arg(spec_.metavar.isEmpty() ? "File" : spec_.metavar);
    const QString filter = spec_.file_filter.isEmpty() ? QStringLiteral("All files (*)") : spec_.file_filter;
    const QString f = spec_.path_mode == "save" ? QFileDialog::getSaveFileName(widget_, title, edit_->text(), filter)
                                                : QFileDialog::getOpenFileName(widget_, title, edit_->text(), filter);
    if (f.isEmpty())
      return;
    edit_->setText(f);
    Q_EMIT edited();
  }
};

/** The sensors of the config as a check list in a drop-down menu; the text is "a,b". */
class SensorsEditor : public ValueEditor
{
public:
  SensorsEditor(const FlagValue& spec, const QString& name) : ValueEditor(spec), button_(new QToolButton), name_(name)
  {
    button_->setObjectName(name);
    button_->setPopupMode(QToolButton::InstantPopup);
    button_->setToolButtonStyle(Qt::ToolButtonTextOnly);
    button_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    button_->setMenu(new QMenu(button_));
    setParent(button_);
    rebuild({}, {});
  }
  QWidget* widget() const override { return button_; }
  QString text() const override { return checked().join(QLatin1Char(',')); }
  void setText(const QString& text) override
  {
    QStringList wanted;
    for (const QString& s : text.split(QLatin1Char(','), kSkipEmptyParts))
      wanted << s.trimmed();
    QStringList sensors = listed();
    for (const QString& s : wanted)
      if (!sensors.contains(s))
        sensors << s;  // saved before the config listed it: kept, and still checked
    rebuild(sensors, wanted);
  }
  void setSensors(const QStringList& sensors) override
  {
    QStringList keep = checked();
    if (keep.isEmpty())
      keep = sensors;  // default: every sensor
    rebuild(sensors, keep);
  }

private:
  QStringList listed() const
  {
    QStringList out;
    for (QAction* a : button_->menu()->actions())
      if (a->isCheckable())
        out << a->text();
    return out;
  }
  QStringList checked() const
  {
    QStringList out;
    for (QAction* a : button_->menu()->actions())
      if (a->isCheckable() && a->isChecked())
        out << a->text();
    return out;
  }
  void rebuild(const QStringList& sensors, const QStringList& checked_now)
  {
    QMenu* menu = button_->menu();
    menu->clear();
    for (const QString& s : sensors)
    {
      QAction* a = menu->addAction(s);
      a->setObjectName(name_ + "_" + s);
      a->setCheckable(true);
      a->setChecked(checked_now.contains(s));
      connect(a, &QAction::toggled, this, [this]() {
        showText();
        Q_EMIT edited();
      });
    }
    if (sensors.isEmpty())
      menu->addAction("(load a config to list the sensors)")->setEnabled(false);
    showText();
  }
  void showText()
  {
    const QStringList now = checked();
    button_->setText(now.isEmpty() ? QStringLiteral("(none selected)") : now.join(", "));
    button_->setToolTip(button_->text());
  }

  QToolButton* button_;
  QString name_;
};

/** A collection selection as calibrate's safe parser reads it ("0-9", "!7", "0-20 !3 !5"). */
class CollectionsEditor : public LineEditor
{
public:
  CollectionsEditor(const FlagValue& spec, const QString& name) : LineEditor(spec, name), helper_(new QToolButton)
  {
    edit_->setPlaceholderText("e.g. 0-9  or  0-20 !7");
    helper_->setObjectName(name + "_helper");
    helper_->setText(QStringLiteral("…"));
    helper_->setPopupMode(QToolButton::InstantPopup);
    helper_->setMenu(new QMenu(helper_));
    helper_->setToolTip("Fill in a range from the dataset's collections");
    widget_ = withButton(edit_, helper_);
    setParent(widget_);
    connect(edit_, &QLineEdit::textChanged, this, [this]() { markValidity(); });
    setCollections({});
  }
  void setCollections(const QStringList& collections) override
  {
    collections_ = collections;
    QMenu* menu = helper_->menu();
    menu->clear();
    if (collections.isEmpty())
    {
      menu->addAction("(no dataset yet: the Collect Data tab lists the collections)")->setEnabled(false);
      return;
    }
    const QString all = QStringLiteral("%1-%2").arg(number(collections.first()), number(collections.last()));
    connect(menu->addAction(QStringLiteral("All %1 collections: %2").arg(collections.size()).arg(all)), &QAction::triggered,
            this, [this, all]() { choose(all); });
    QMenu* leave_out = menu->addMenu("Leave out");
    for (const QString& c : collections)
      connect(leave_out->addAction(QStringLiteral("collection %1").arg(c)), &QAction::triggered, this, [this, c]() {
        QString now = edit_->text().trimmed();
        if (now.isEmpty())
          now = QStringLiteral("%1-%2").arg(number(collections_.first()), number(collections_.last()));
        choose(now + QStringLiteral(" !") + number(c));
      });
    edit_->setToolTip(QStringLiteral("The dataset has %1 collections (%2 … %3). Ranges and exclusions: 0-9, 0-20 !7")
                          .arg(collections.size())
                          .arg(collections.first(), collections.last()));
  }
  /** A range of every collection, e.g. "0-7" ("" without a dataset). */
  QString datasetValue() const override
  {
    return collections_.isEmpty() ? QString()
                                  : QStringLiteral("%1-%2").arg(number(collections_.first()), number(collections_.last()));
  }

private:
  static QString number(const QString& key)
  {
    bool ok = false;
    const int n = key.toInt(&ok);
    return ok ? QString::number(n) : key;
  }
  void choose(const QString& text)
  {
    edit_->setText(text);
    Q_EMIT edited();
  }
  void markValidity()
  {
    static const QRegularExpression tokens(
        QStringLiteral(R"(^\s*(all|(!?\s*\w+(\s*-\s*\d+)?)([\s,]+!?\s*\w+(\s*-\s*\d+)?)*)?\s*$)"));
    const QString t = edit_->text();
    const bool ok = t.trimmed().startsWith("lambda") || tokens.match(t).hasMatch();
    edit_->setStyleSheet(ok ? QString() : QString(kInvalidStyle));
    edit_->setProperty("invalid", !ok);
    if (!ok)
      edit_->setToolTip("Not a collection selection: use ranges and exclusions such as 0-9 or 0-20 !7");
  }

  QToolButton* helper_;
  QStringList collections_;
};

}  // namespace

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

ValueEditor* ValueEditor::create(const FlagValue& spec, const QJsonValue& default_value, const QString& name)
{
  if (spec.type == "int")
    return new IntEditor(spec, name);
  if (spec.type == "float")
    return new FloatEditor(spec, default_value, name);
  if (spec.type == "choice")
    return new ChoiceEditor(spec, name);
  if (spec.type == "selection" && spec.selects == "sensors")
    return new SensorsEditor(spec, name);
  if (spec.type == "selection" && spec.selects == "collections")
    return new CollectionsEditor(spec, name);
  return new LineEditor(spec, name);  // path (with its file dialog), string, anything else as text
}

QString flagLabel(const Flag& flag)
{
  QString words = flag.long_name;
  while (words.startsWith(QLatin1Char('-')))
    words.remove(0, 1);
  if (words.isEmpty())
    words = flag.dest;
  words.replace(QLatin1Char('_'), QLatin1Char(' '));
  if (!words.isEmpty())
    words[0] = words[0].toUpper();
  return words;
}

int floatDecimals(const FlagValue& spec, const QJsonValue& default_value)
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
  need(spec.suggested);
  need(default_value);
  if (spec.has_min)
    need(QJsonValue(spec.min));
  if (spec.has_max)
    need(QJsonValue(spec.max));
  if (spec.unit == "m" || spec.unit == "rad")
    decimals = std::max(decimals, 3);
  return std::min(decimals, 6);
}

}  // namespace atom_rviz_calibration
