#include "atom_rviz_calibration/tabs/calibration/sensor_quality.h"

#include <QStringList>

#include <cmath>
#include <limits>

namespace atom_rviz_calibration
{
namespace
{
using T = QualityThresholds;

Quality worse(Quality a, Quality b)
{
  return static_cast<int>(a) > static_cast<int>(b) ? a : b;
}

Quality ofResidual(double n)
{
  return n <= T::kResidualGood ? Quality::Good : n <= T::kResidualFair ? Quality::Fair : Quality::Poor;
}

Quality ofSigma(double t_mm, double r_deg)
{
  if (std::isnan(t_mm) || std::isnan(r_deg))
    return Quality::Unknown;  // not in the results: not judged
  if (std::isinf(t_mm) || std::isinf(r_deg))
    return Quality::Poor;
  if (t_mm <= T::kSigmaTGoodMm && r_deg <= T::kSigmaRGoodDeg)
    return Quality::Good;
  if (t_mm <= T::kSigmaTFairMm && r_deg <= T::kSigmaRFairDeg)
    return Quality::Fair;
  return Quality::Poor;
}

QString word(Quality q)
{
  switch (q)
  {
    case Quality::Good:
      return QStringLiteral("✓ good");
    case Quality::Fair:
      return QStringLiteral("⚠ fair");
    case Quality::Poor:
      return QStringLiteral("✗ poor");
    case Quality::Anchored:
      return QStringLiteral("anchored");
    case Quality::Unknown:
      break;
  }
  return QStringLiteral("–");
}
}  // namespace

QString qualityColour(Quality q)
{
  switch (q)
  {
    case Quality::Good:
      return QStringLiteral("#2e7d32");
    case Quality::Fair:
      return QStringLiteral("#e68a00");
    case Quality::Poor:
      return QStringLiteral("#c62828");
    case Quality::Anchored:
    case Quality::Unknown:
      break;
  }
  return QStringLiteral("#757575");
}

SensorQuality sensorQuality(const SensorResult& s)
{
  SensorQuality q;
  q.normalised = std::numeric_limits<double>::quiet_NaN();
  if (s.anchored)
  {
    q.level = Quality::Anchored;
    q.text = word(q.level);
    q.reason = QStringLiteral("Held fixed (anchored): its pose is not estimated.");
    return q;
  }
  const double rms = s.rms_per_coordinate;
  const bool have_residual = !std::isnan(rms) && !std::isnan(s.noise_configured) && s.noise_configured > 0;
  if (!have_residual)
  {
    q.text = word(Quality::Unknown);
    q.reason = QStringLiteral("The results give no RMS or configured noise σ for this sensor.");
    return q;
  }
  q.normalised = rms / s.noise_configured;
  const Quality by_residual = ofResidual(q.normalised);
  const Quality by_sigma = ofSigma(s.sigma_t_mm, s.sigma_r_deg);
  q.level = by_sigma == Quality::Unknown ? by_residual : worse(by_residual, by_sigma);
  q.text = QStringLiteral("%1 · %2").arg(word(q.level)).arg(q.normalised, 0, 'f', q.normalised < 10 ? 1 : 0);
  const QString unit = s.units == "m" ? QStringLiteral("mm") : s.units;
  const double scale = s.units == "m" ? 1000.0 : 1.0;
  QStringList lines;
  lines << QStringLiteral("Normalised residual %1 = RMS %2 %4 / configured σ %3 %4 (green ≤ %5, amber ≤ %6): %7")
               .arg(q.normalised, 0, 'f', 2)
               .arg(rms * scale, 0, 'g', 3)
               .arg(s.noise_configured * scale, 0, 'g', 3)
               .arg(unit)
               .arg(T::kResidualGood)
               .arg(T::kResidualFair)
               .arg(word(by_residual));
  if (std::isnan(s.sigma_t_mm) || std::isnan(s.sigma_r_deg))
    lines << QStringLiteral("Pose σ not in the results: judged by the residual only.");
  else
    lines << QStringLiteral("Pose σ %1 mm / %2° (green ≤ %3 mm and ≤ %4°, amber ≤ %5 mm and ≤ %6°): %7")
                 .arg(s.sigma_t_mm, 0, 'f', 2)
                 .arg(s.sigma_r_deg, 0, 'f', 3)
                 .arg(T::kSigmaTGoodMm)
                 .arg(T::kSigmaRGoodDeg)
                 .arg(T::kSigmaTFairMm)
                 .arg(T::kSigmaRFairDeg)
                 .arg(word(by_sigma));
  if (q.level == Quality::Poor && by_residual == Quality::Poor)
    lines << QStringLiteral("Residuals far above the noise: a wrong initial guess, bad detections or a wrong σ.");
  else if (q.level != Quality::Good && (by_sigma == Quality::Fair || by_sigma == Quality::Poor))
    lines << QStringLiteral("The pose is weakly determined: more varied collections (tilt, distance) help.");
  q.reason = lines.join('\n');
  return q;
}

}  // namespace atom_rviz_calibration
