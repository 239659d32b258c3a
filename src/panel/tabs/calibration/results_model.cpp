#include "atom_rviz_calibration/tabs/calibration/results_model.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <cmath>
#include <limits>

namespace atom_rviz_calibration
{
namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number(const QJsonObject& o, const char* key)
{
  const QJsonValue v = o.value(key);
  return v.isDouble() ? v.toDouble() : kNaN;
}

double firstNumber(const QJsonObject& o, const char* a, const char* b)
{
  const double x = number(o, a);
  return std::isnan(x) ? number(o, b) : x;
}

DetectionResult detection(const QJsonObject& o)
{
  DetectionResult d;
  d.collection = o.value("collection").toString();
  d.sensor = o.value("sensor").toString();
  d.normalised_rms = number(o, "normalised_rms");
  d.rms = number(o, "rms");
  d.units = o.value("units").toString();
  d.round = o.value("round").toInt(0);
  d.gross = o.value("gross").toBool(false);
  d.reason = o.value("reason").toString();
  return d;
}
}  // namespace

bool CalibrationResults::hasErrors() const
{
  for (const SensorResult& s : sensors)
    if (!std::isnan(s.error_t_mm))
      return true;
  return false;
}

Verdict verdictOf(const QString& token, const QString& status, int exit_code)
{
  if (token == "converged")
    return Verdict::Converged;
  if (token == "converged_with_outliers")
    return Verdict::ConvergedWithOutliers;
  if (token == "failed")
    return Verdict::Failed;
  if (token == "stopped")
    return Verdict::Stopped;
  // An older calibrate: no token; its status text and exit code say the same.
  if (exit_code == 3 || status.startsWith("converged with outliers"))
    return Verdict::ConvergedWithOutliers;
  if (exit_code == 130 || status.startsWith("stopped"))
    return Verdict::Stopped;
  if (status.startsWith("converged") && (exit_code == 0 || exit_code == -1))
    return Verdict::Converged;
  if (status.isEmpty() && exit_code == -1)
    return Verdict::Unknown;
  return Verdict::Failed;
}

QString verdictWords(Verdict v)
{
  switch (v)
  {
    case Verdict::Converged:
      return QStringLiteral("converged");
    case Verdict::ConvergedWithOutliers:
      return QStringLiteral("converged with outliers");
    case Verdict::Failed:
      return QStringLiteral("failed");
    case Verdict::Stopped:
      return QStringLiteral("stopped");
    case Verdict::Unknown:
      break;
  }
  return QStringLiteral("no result");
}

CalibrationResults parseResults(const QByteArray& json)
{
  CalibrationResults out;
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(json, &err);
  if (err.error != QJsonParseError::NoError || !doc.isObject())
  {
    out.error = QStringLiteral("not valid JSON: %1").arg(err.errorString());
    return out;
  }
  const QJsonObject root = doc.object();
  out.status = root.value("status").toString();
  out.verdict_token = root.value("verdict").toString();
  out.message = root.value("message").toString();
  out.exit_code = root.value("exit_code").isDouble() ? root.value("exit_code").toInt() : -1;
  out.verdict = verdictOf(out.verdict_token, out.status, out.exit_code);
  if (out.verdict_token.isEmpty())
    out.verdict_token = verdictWords(out.verdict).replace(' ', '_');
  out.iterations = root.value("iterations").toInt();
  out.elapsed = root.value("elapsed").toDouble();
  out.noise_estimation = root.value("noise_estimation").toString();
  out.threshold_sigma = root.value("rejection").toObject().value("threshold_sigma").toDouble(0);

  const QJsonObject sensors = root.value("sensors").toObject();
  for (auto it = sensors.begin(); it != sensors.end(); ++it)
  {
    const QJsonObject s = it.value().toObject();
    SensorResult r;
    r.name = it.key();
    r.modality = s.value("modality").toString();
    r.units = s.value("units").toString();
    r.rms_per_coordinate = firstNumber(s, "rms_per_coordinate", "rms");
    r.rms_per_point = number(s, "rms_per_point");
    r.noise_estimated = number(s, "noise_sigma_estimated");
    r.noise_configured = firstNumber(s, "noise_sigma_configured", "noise_sigma");
    r.sigma_t_mm = number(s, "sigma_translation_mm");
    r.sigma_r_deg = number(s, "sigma_rotation_deg");
    r.error_t_mm = number(s, "error_translation_mm");
    r.error_r_deg = number(s, "error_rotation_deg");
    r.n_residuals = s.value("n_residuals").toInt();
    r.n_detections = s.value("n_detections").isDouble() ? s.value("n_detections").toInt() : -1;
    r.n_rejected = s.value("n_rejected").toInt(0);
    r.anchored = s.value("anchored").toBool(false);
    out.sensors.push_back(r);
  }
  for (const QJsonValue& d : root.value("rejected").toArray())
    out.rejected.push_back(detection(d.toObject()));
  for (const QJsonValue& d : root.value("outliers").toArray())
    out.outliers.push_back(detection(d.toObject()));
  const QJsonObject dropped = root.value("dropped_collections").toObject();
  for (auto it = dropped.begin(); it != dropped.end(); ++it)
    out.dropped.insert(it.key(), it.value().toString());
  const QJsonObject outputs = root.value("outputs").toObject();
  out.output_urdf = outputs.value("urdf").toString();
  out.output_json = outputs.value("json").toString();
  const QJsonObject errors = outputs.value("errors").toObject();
  for (auto it = errors.begin(); it != errors.end(); ++it)
    out.output_errors.insert(it.key(), it.value().toString());
  out.ok = true;
  return out;
}

}  // namespace atom_rviz_calibration
