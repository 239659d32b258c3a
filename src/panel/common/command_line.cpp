#include "atom_rviz_calibration/common/command_line.h"

#include <QRegularExpression>

namespace atom_rviz_calibration
{
QString quoteForDisplay(const QString& arg, bool force_quotes)
{
  static const QRegularExpression plain(QStringLiteral("^[A-Za-z0-9_,.:/=+@%-]+$"));
  const bool is_plain = plain.match(arg).hasMatch();
  if (is_plain && !force_quotes)
    return arg;
  if (is_plain)
    return QLatin1Char('"') + arg + QLatin1Char('"');
  QString escaped = arg;
  escaped.replace(QLatin1Char('\''), QStringLiteral("'\\''"));
  return QLatin1Char('\'') + escaped + QLatin1Char('\'');
}

QString commandLineForDisplay(const QString& program, const QStringList& args, const QSet<QString>& quoted_flags)
{
  QStringList parts{ quoteForDisplay(program) };
  QString current_flag;
  for (const QString& arg : args)
  {
    const bool is_flag = arg.startsWith(QLatin1Char('-')) && arg.size() > 1 && !arg[1].isDigit();
    if (is_flag)
    {
      current_flag = arg;
      parts << quoteForDisplay(arg);
    }
    else
      parts << quoteForDisplay(arg, quoted_flags.contains(current_flag));
  }
  return parts.join(QLatin1Char(' '));
}

}  // namespace atom_rviz_calibration
