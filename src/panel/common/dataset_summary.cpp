#include "atom_rviz_calibration/common/dataset_summary.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QMap>

#include <algorithm>

namespace atom_rviz_calibration
{
bool CollectionSummary::anyPartial() const
{
  for (const SensorLabelSummary& l : labels)
    if (l.partial)
      return true;
  return false;
}

QStringList DatasetSummary::collectionNames() const
{
  QStringList names;
  for (const CollectionSummary& c : collections)
    names << c.name;
  return names;
}

DatasetSummary summariseDataset(const QByteArray& dataset_json)
{
  DatasetSummary out;
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(dataset_json, &err);
  if (err.error != QJsonParseError::NoError || !doc.isObject())
  {
    out.error = QStringLiteral("dataset_json is not a JSON object (%1 at offset %2)")
                    .arg(err.errorString())
                    .arg(err.offset);
    return out;
  }
  const QJsonObject root = doc.object();
  const QJsonObject meta = root.value("_metadata").toObject();
  out.dataset_path = meta.value("dataset_file").toString(meta.value("path").toString());
  const QJsonObject patterns = root.value("patterns").toObject();
  QMap<QString, int> corners;
  for (auto it = patterns.begin(); it != patterns.end(); ++it)
  {
    out.patterns << it.key();
    corners.insert(it.key(), it.value().toObject().value("corners").toArray().size());
  }
  const QJsonObject sensors = root.value("sensors").toObject();
  QMap<QString, QString> modality;
  for (auto it = sensors.begin(); it != sensors.end(); ++it)
  {
    out.sensors << it.key();
    modality.insert(it.key(), it.value().toObject().value("modality").toString());
  }

  const QJsonObject collections = root.value("collections").toObject();
  for (auto c = collections.begin(); c != collections.end(); ++c)
  {
    CollectionSummary cs;
    cs.name = c.key();
    const QJsonObject labels = c.value().toObject().value("labels").toObject();
    for (auto p = labels.begin(); p != labels.end(); ++p)
    {
      if (!out.patterns.contains(p.key()))
        out.patterns << p.key();
      const QJsonObject per_sensor = p.value().toObject();
      for (auto s = per_sensor.begin(); s != per_sensor.end(); ++s)
      {
        const QJsonObject label = s.value().toObject();
        SensorLabelSummary ls;
        ls.pattern = p.key();
        ls.sensor = s.key();
        ls.detected = label.value("detected").toBool(false);
        ls.num_points = label.value("idxs").toArray().size();
        if (modality.value(ls.sensor) == "rgb" && corners.value(ls.pattern) > 0)  // depth labels are board points
        {
          ls.expected_points = corners.value(ls.pattern);
          ls.partial = ls.detected && ls.num_points < ls.expected_points;
        }
        cs.labels.push_back(ls);
      }
    }
    out.collections.push_back(cs);
  }
  if (out.sensors.isEmpty())  // no sensors section: every sensor with a label
    for (const CollectionSummary& c : out.collections)
      for (const SensorLabelSummary& l : c.labels)
        if (!out.sensors.contains(l.sensor))
          out.sensors << l.sensor;
  const QString first = out.patterns.value(0);
  for (CollectionSummary& c : out.collections)
  {
    c.sensor_count = out.sensors.size();
    for (const QString& s : out.sensors)
    {
      bool seen = false;
      for (const SensorLabelSummary& l : c.labels)
        seen = seen || (l.sensor == s && l.pattern == first && l.detected && l.num_points > 0);
      if (seen)
        ++c.detected_count;
      else
        c.missing << s;
    }
  }
  std::sort(out.collections.begin(), out.collections.end(),
            [](const CollectionSummary& a, const CollectionSummary& b) { return collectionBefore(a.name, b.name); });
  out.ok = true;
  return out;
}

bool collectionBefore(const QString& a, const QString& b)
{
  // Zero-padded names sort correctly as strings; sort by length first for names past "999".
  return a.size() != b.size() ? a.size() < b.size() : a < b;
}

DatasetSummary summariseRows(const QByteArray& rows_json, const QStringList& sensor_order)
{
  DatasetSummary out;
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(rows_json, &err);
  if (err.error != QJsonParseError::NoError || !doc.isArray())
  {
    out.error = QStringLiteral("rows_json is not a JSON list (%1 at offset %2)").arg(err.errorString()).arg(err.offset);
    return out;
  }
  out.sensors = sensor_order;
  const QJsonArray rows = doc.array();
  out.collections.reserve(rows.size());
  for (const QJsonValue& v : rows)
  {
    const QJsonObject row = v.toObject();
    CollectionSummary c;
    c.name = row.value("key").toString();
    if (c.name.isEmpty())
    {
      out.error = QStringLiteral("rows_json: a row without \"key\"");
      return out;
    }
    c.stamp = row.value("stamp").toDouble();
    const QJsonObject states = row.value("sensors").toObject();
    QStringList names = sensor_order;
    for (auto it = states.begin(); it != states.end(); ++it)
      if (!names.contains(it.key()))
        names << it.key();
    for (const QString& s : names)
    {
      if (!states.contains(s))
        continue;
      if (!out.sensors.contains(s))
        out.sensors << s;
      const QString state = states.value(s).toString();
      SensorLabelSummary l;
      l.sensor = s;
      l.counted = false;
      l.partial = state == "partial";
      l.detected = state == "detected" || l.partial;
      l.no_data = state == "no_data";
      c.labels.push_back(l);
      ++c.sensor_count;
      if (l.detected)
        ++c.detected_count;
      else
        c.missing << s;
    }
    out.collections.push_back(c);
  }
  std::sort(out.collections.begin(), out.collections.end(),
            [](const CollectionSummary& a, const CollectionSummary& b) { return collectionBefore(a.name, b.name); });
  out.ok = true;
  return out;
}

QString findGroundTruth(const QString& dataset_path)
{
  if (dataset_path.isEmpty())
    return {};
  const QDir here = QFileInfo(dataset_path).absoluteDir();
  for (const QString& candidate : { here.filePath("ground_truth.json"), here.filePath("true.urdf"),
                                    here.filePath("../ground_truth/ground_truth.json"),
                                    here.filePath("../ground_truth/true.urdf") })
    if (QFileInfo(candidate).isFile())
      return QFileInfo(candidate).absoluteFilePath();
  return {};
}

}  // namespace atom_rviz_calibration
