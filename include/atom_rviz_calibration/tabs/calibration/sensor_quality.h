#pragma once

#include <QString>

#include "atom_rviz_calibration/tabs/calibration/results_model.h"

namespace atom_rviz_calibration
{
/** @brief A sensor's quality after a calibration: green, amber, red (or not judged). */
enum class Quality
{
  Good,      ///< green
  Fair,      ///< amber
  Poor,      ///< red
  Anchored,  ///< held fixed: nothing to judge
  Unknown    ///< the results lack the numbers
};

/**
 * @brief The thresholds of the verdict (the README states the same numbers).
 *
 * Normalised residual n = RMS per coordinate / the configured noise σ (-rgb_sigma in px,
 * -lidar_sigma in m): green n ≤ 1.5, amber n ≤ 3, red beyond. Pose uncertainty (1 σ):
 * green σ_t ≤ 5 mm and σ_r ≤ 0.25°, amber σ_t ≤ 20 mm and σ_r ≤ 1°, red beyond (or
 * unobservable). The worse of the two decides.
 */
struct QualityThresholds
{
  static constexpr double kResidualGood = 1.5;
  static constexpr double kResidualFair = 3.0;
  static constexpr double kSigmaTGoodMm = 5.0;
  static constexpr double kSigmaTFairMm = 20.0;
  static constexpr double kSigmaRGoodDeg = 0.25;
  static constexpr double kSigmaRFairDeg = 1.0;
};

/** @brief One sensor's verdict. */
struct SensorQuality
{
  Quality level = Quality::Unknown;
  double normalised = 0;  ///< RMS / configured σ (NaN when unknown)
  QString text;           ///< cell text, e.g. "✓ good · 0.8"
  QString reason;         ///< tooltip: the numbers against the thresholds
};

/** @brief The verdict of @p sensor (see QualityThresholds). */
SensorQuality sensorQuality(const SensorResult& sensor);

/** @brief Colour (#rrggbb) of @p q. */
QString qualityColour(Quality q);

}  // namespace atom_rviz_calibration
