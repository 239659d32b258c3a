#include "atom_rviz_calibration/common/results_marks.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QList>

#include <algorithm>

namespace atom_rviz_calibration
{
QMap<QString, QString> outlierCollections(const QByteArray& results_json)
{
  QMap<QString, QString> out;
  const QJsonObject root = QJsonDocument::fromJson(results_json).object();
  auto add = [&out](const QString& collection, const QString& why) {
    if (collection.isEmpty())
      return;
    QString& text = out[collection];
    if (!text.contains(why))
      text = text.isEmpty() ? why : text + "; " + why;
  };
  for (const char* key : { "outliers", "rejected" })
    for (const QJsonValue& v : root.value(key).toArray())
    {
      const QJsonObject o = v.toObject();
      const double n = o.value("normalised_rms").toDouble(-1.0);
      add(o.value("collection").toString(),
          n >= 0 ? QStringLiteral("%1 %2σ").arg(o.value("sensor").toString()).arg(n, 0, 'f', 0) : o.value("sensor").toString());
    }
  const QJsonObject dropped = root.value("dropped_collections").toObject();
  for (auto it = dropped.begin(); it != dropped.end(); ++it)
  {
    const QString why = it.value().toString();
    if (!why.startsWith("incomplete"))
      add(it.key(), why);
  }
  return out;
}

QString exclusionSelection(const QStringList& excluded)
{
  // Runs of consecutive numbers become ranges ("!3-9"): a long exclusion stays a short flag.
  QList<int> numbers;
  for (const QString& name : excluded)
  {
    bool ok = false;
    const int n = name.toInt(&ok);
    if (ok)
      numbers << n;
  }
  std::sort(numbers.begin(), numbers.end());
  QStringList parts;
  for (int i = 0; i < numbers.size();)
  {
    int j = i;
    while (j + 1 < numbers.size() && numbers[j + 1] <= numbers[j] + 1)
      ++j;
    parts << (numbers[j] == numbers[i] ? QStringLiteral("!%1").arg(numbers[i])
                                       : QStringLiteral("!%1-%2").arg(numbers[i]).arg(numbers[j]));
    i = j + 1;
  }
  return parts.join(",");
}

}  // namespace atom_rviz_calibration
