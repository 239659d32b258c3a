// ArgumentTable: the help text and the .rviz settings (by dest).
#include <QTableWidget>

#include "atom_rviz_calibration/tabs/calibration/argument_table.h"

namespace atom_rviz_calibration
{
QString ArgumentTable::helpHtml() const
{
  QString text = "<p><b>rosrun atom_rviz_calibration calibrate</b> arguments:</p><table>";
  QString group;
  for (const Flag& f : flags_.flags)
  {
    if (f.group != group)
    {
      group = f.group;
      text += QStringLiteral("<tr><td colspan=\"2\"><br><b>%1</b></td></tr>").arg(flags_.groupTitle(group).toHtmlEscaped());
    }
    const QString summary = f.valueSummary();
    text += QStringLiteral("<tr><td><tt>%1&nbsp;%2</tt>&nbsp;&nbsp;</td><td>%3%4</td></tr>")
                .arg(f.name, f.syntax().toHtmlEscaped(), f.help.toHtmlEscaped(),
                     summary.isEmpty() ? QString() : QStringLiteral(" <i>(%1)</i>").arg(summary.toHtmlEscaped()));
  }
  return text + "</table>";
}

void ArgumentTable::save(rviz::Config config) const
{
  const FlagStates all = states();
  for (auto it = all.begin(); it != all.end(); ++it)
  {
    if (it.key() != kDatasetDest && isSuggested(it.key()))
      continue;  // suggested here (e.g. -ox beside the dataset): suggested again next time
    rviz::Config c = config.mapMakeChild(it.key());
    c.mapSetValue("On", it->on);
    if (it->values.size() == 1)
      c.mapSetValue("Value", it->values.first());
    else if (it->values.size() > 1)
    {
      rviz::Config list = c.mapMakeChild("Values");
      for (const QString& v : it->values)
        list.listAppendNew().setValue(v);
    }
  }
}

void ArgumentTable::load(const rviz::Config& config)
{
  FlagStates loaded;
  for (rviz::Config::MapIterator it = config.mapIterator(); it.isValid(); it.advance())
  {
    const rviz::Config c = it.currentChild();
    if (c.getType() != rviz::Config::Map)
      continue;  // not a flag entry: ignored
    FlagState s;
    c.mapGetBool("On", &s.on);
    QString value;
    if (c.mapGetString("Value", &value))
      s.values << value;
    const rviz::Config list = c.mapGetChild("Values");
    for (int i = 0; i < list.listLength(); ++i)
      s.values << list.listChildAt(i).getValue().toString();
    loaded.insert(it.currentKey(), s);
    if (s.on || !s.values.join(QString()).trimmed().isEmpty())
      touched_.insert(it.currentKey());  // a choice made earlier (an entry off and empty is no choice)
  }
  if (!ready_)
  {
    pending_ = loaded;
    return;
  }
  loading_ = true;
  for (auto it = loaded.begin(); it != loaded.end(); ++it)
    applyState(it.key(), it.value());
  loading_ = false;
  Q_EMIT changed();
}

}  // namespace atom_rviz_calibration
