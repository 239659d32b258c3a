#include "atom_rviz_calibration/common/dataset_summary.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <algorithm>

namespace atom_rviz_calibration
{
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
  for (auto it = patterns.begin(); it != patterns.end(); ++it)
    out.patterns << it.key();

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
        cs.labels.push_back(ls);
      }
    }
    out.collections.push_back(cs);
  }
  // Zero-padded names sort correctly as strings; sort by length first for names past "999".
  std::sort(out.collections.begin(), out.collections.end(), [](const CollectionSummary& a, const CollectionSummary& b) {
    return a.name.size() != b.name.size() ? a.name.size() < b.name.size() : a.name < b.name;
  });
  out.ok = true;
  return out;
}

}  // namespace atom_rviz_calibration
