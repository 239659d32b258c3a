// Pure logic of the per-sensor quality verdict of the Calibration tab's results table: the
// normalised residual (RMS per coordinate / configured noise σ) and the pose σ against the
// thresholds the README states; the worse of the two decides.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "atom_rviz_calibration/tabs/calibration/sensor_quality.h"

using namespace atom_rviz_calibration;

namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SensorResult camera(double rms_px, double sigma_t_mm, double sigma_r_deg)
{
  SensorResult s;
  s.name = "hand_camera";
  s.units = "px";
  s.rms_per_coordinate = rms_px;
  s.noise_configured = 0.5;
  s.sigma_t_mm = sigma_t_mm;
  s.sigma_r_deg = sigma_r_deg;
  return s;
}
}  // namespace

TEST(SensorQuality, ResidualThresholdsAtOneAndAHalfAndThreeSigma)
{
  EXPECT_EQ(sensorQuality(camera(0.41, 0.3, 0.01)).level, Quality::Good);   // 0.82
  EXPECT_EQ(sensorQuality(camera(0.75, 0.3, 0.01)).level, Quality::Good);   // 1.5: still green
  EXPECT_EQ(sensorQuality(camera(0.76, 0.3, 0.01)).level, Quality::Fair);   // 1.52
  EXPECT_EQ(sensorQuality(camera(1.5, 0.3, 0.01)).level, Quality::Fair);    // 3.0
  EXPECT_EQ(sensorQuality(camera(1.6, 0.3, 0.01)).level, Quality::Poor);    // 3.2
  const SensorQuality q = sensorQuality(camera(0.41, 0.3, 0.01));
  EXPECT_NEAR(q.normalised, 0.82, 1e-9);
  EXPECT_EQ(q.text, "✓ good · 0.8");
  EXPECT_TRUE(q.reason.contains("RMS 0.41 px / configured σ 0.5 px")) << q.reason.toStdString();
}

TEST(SensorQuality, PoseSigmaThresholdsAndTheWorseDecides)
{
  EXPECT_EQ(sensorQuality(camera(0.4, 5.0, 0.25)).level, Quality::Good);
  EXPECT_EQ(sensorQuality(camera(0.4, 5.1, 0.1)).level, Quality::Fair) << "translation σ above 5 mm";
  EXPECT_EQ(sensorQuality(camera(0.4, 1.0, 0.3)).level, Quality::Fair) << "rotation σ above 0.25°";
  EXPECT_EQ(sensorQuality(camera(0.4, 25.0, 0.1)).level, Quality::Poor) << "translation σ above 20 mm";
  EXPECT_EQ(sensorQuality(camera(0.4, 1.0, 1.5)).level, Quality::Poor) << "rotation σ above 1°";
  EXPECT_EQ(sensorQuality(camera(1.0, 25.0, 0.1)).level, Quality::Poor) << "fair residual, poor σ: poor";
  EXPECT_EQ(sensorQuality(camera(2.0, 0.3, 0.01)).level, Quality::Poor) << "poor residual, good σ: poor";
  const SensorQuality weak = sensorQuality(camera(0.4, 12.0, 0.1));
  EXPECT_TRUE(weak.reason.contains("weakly determined")) << weak.reason.toStdString();
}

TEST(SensorQuality, LidarInMillimetresAnchoredAndMissingNumbers)
{
  SensorResult lidar;
  lidar.units = "m";
  lidar.rms_per_coordinate = 0.025;
  lidar.noise_configured = 0.01;
  lidar.sigma_t_mm = 1.2;
  lidar.sigma_r_deg = 0.05;
  const SensorQuality q = sensorQuality(lidar);
  EXPECT_EQ(q.level, Quality::Fair);  // 2.5
  EXPECT_TRUE(q.reason.contains("RMS 25 mm / configured σ 10 mm")) << q.reason.toStdString();

  SensorResult anchored = lidar;
  anchored.anchored = true;
  EXPECT_EQ(sensorQuality(anchored).level, Quality::Anchored);
  EXPECT_EQ(sensorQuality(anchored).text, "anchored");

  SensorResult unknown = lidar;
  unknown.noise_configured = kNaN;
  EXPECT_EQ(sensorQuality(unknown).level, Quality::Unknown);
  EXPECT_TRUE(std::isnan(sensorQuality(unknown).normalised));

  SensorResult no_sigma = lidar;
  no_sigma.rms_per_coordinate = 0.012;
  no_sigma.sigma_t_mm = kNaN;
  no_sigma.sigma_r_deg = kNaN;
  EXPECT_EQ(sensorQuality(no_sigma).level, Quality::Good) << "judged by the residual alone";
  EXPECT_TRUE(sensorQuality(no_sigma).reason.contains("residual only"));
  EXPECT_EQ(qualityColour(Quality::Good), "#2e7d32");
  EXPECT_EQ(qualityColour(Quality::Poor), "#c62828");
}
