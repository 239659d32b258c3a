#include <QAction>
#include <QFontMetrics>
#include <QLineEdit>
#include <QMenu>
#include <QRegularExpression>
#include <QToolButton>

#include <algorithm>

#include "atom_rviz_calibration/common/qt_compat.h"
#include "atom_rviz_calibration/tabs/calibration/value_editors.h"

namespace atom_rviz_calibration
{
namespace
{
const char* kInvalidStyle = "border: 2px solid #d9534f; border-radius: 3px;";

/** A drop-down button whose text is elided to its width (the tooltip has it in full). */
class ElidingButton : public QToolButton
{
public:
  void setFullText(const QString& text)
  {
    full_ = text;
    setToolTip(text);
    elide();
  }
  QSize sizeHint() const override
  {
    QSize s = QToolButton::sizeHint();
    s.setWidth(std::min(s.width(), 160));
    return s;
  }
  QSize minimumSizeHint() const override
  {
    QSize s = QToolButton::minimumSizeHint();
    s.setWidth(std::min(s.width(), 60));
    return s;
  }

protected:
  void resizeEvent(QResizeEvent* event) override
  {
    QToolButton::resizeEvent(event);
    elide();
  }

private:
  void elide()
  {
    const int room = std::max(20, width() - 28);  // less the menu arrow and margins
    setText(fontMetrics().elidedText(full_, Qt::ElideRight, room));
  }
  QString full_;
};

/** The sensors of the config as a check list in a drop-down menu; the text is "a,b". */
class SensorsEditor : public ValueEditor
{
public:
  SensorsEditor(const FlagValue& desc, const QString& name) : ValueEditor(desc), button_(new ElidingButton), name_(name)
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
    button_->setFullText(now.isEmpty() ? QStringLiteral("(none selected)") : now.join(", "));
  }

  ElidingButton* button_;
  QString name_;
};

/** A collection selection as calibrate's safe parser reads it ("0-9", "!7", "0-20 !3 !5"). */
class CollectionsEditor : public LineEditor
{
public:
  CollectionsEditor(const FlagValue& desc, const QString& name) : LineEditor(desc, name), helper_(new QToolButton)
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

ValueEditor* newSensorsEditor(const FlagValue& desc, const QString& name)
{
  return new SensorsEditor(desc, name);
}

ValueEditor* newCollectionsEditor(const FlagValue& desc, const QString& name)
{
  return new CollectionsEditor(desc, name);
}

}  // namespace atom_rviz_calibration
