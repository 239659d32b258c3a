// Pure logic of the panel (no ROS master, no widgets): rotation maths, the calibrate command
// line, the dataset summary the Collect Data tree is built from.
#include <gtest/gtest.h>

#include <QByteArray>
#include <QString>
#include <QStringList>

#include <cmath>
#include <random>

#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>

#include "atom_rviz_calibration/calibrate_command.h"
#include "atom_rviz_calibration/panel_types.h"
#include "atom_rviz_calibration/pose_math.h"

using namespace atom_rviz_calibration;

namespace
{
constexpr double kDeg = M_PI / 180.0;

// q and -q are the same rotation.
double quaternionDistance(const std::array<double, 4>& a, const tf2::Quaternion& b)
{
  const double dot = a[0] * b.x() + a[1] * b.y() + a[2] * b.z() + a[3] * b.w();
  return 1.0 - std::abs(dot);
}
}  // namespace

TEST(PoseMath, YawOnlyIsARotationAboutZ)
{
  const auto q = quaternionFromRpy({ 0, 0, 30 * kDeg });
  EXPECT_NEAR(q[0], 0.0, 1e-12);
  EXPECT_NEAR(q[1], 0.0, 1e-12);
  EXPECT_NEAR(q[2], std::sin(15 * kDeg), 1e-12);
  EXPECT_NEAR(q[3], std::cos(15 * kDeg), 1e-12);
}

TEST(PoseMath, MatchesTf2SetRpyOnRandomAngles)
{
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), half(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int i = 0; i < 500; ++i)
  {
    const Rpy rpy{ angle(rng), half(rng), angle(rng) };
    tf2::Quaternion expected;
    expected.setRPY(rpy.roll, rpy.pitch, rpy.yaw);  // URDF / fixed-axis XYZ convention
    EXPECT_LT(quaternionDistance(quaternionFromRpy(rpy), expected), 1e-12) << "sample " << i;
  }
}

TEST(PoseMath, RoundTripsThroughQuaternion)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI + 1e-6, M_PI - 1e-6), half(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int i = 0; i < 500; ++i)
  {
    const Rpy rpy{ angle(rng), half(rng), angle(rng) };
    const Rpy back = rpyFromQuaternion(quaternionFromRpy(rpy));
    EXPECT_NEAR(back.roll, rpy.roll, 1e-9);
    EXPECT_NEAR(back.pitch, rpy.pitch, 1e-9);
    EXPECT_NEAR(back.yaw, rpy.yaw, 1e-9);
  }
}

TEST(PoseMath, GimbalLockStillGivesTheSameRotation)
{
  const Rpy locked{ 0.3, M_PI / 2, -0.4 };
  const auto q = quaternionFromRpy(locked);
  const Rpy back = rpyFromQuaternion(q);
  const auto q2 = quaternionFromRpy(back);
  tf2::Quaternion t(q[0], q[1], q[2], q[3]);
  EXPECT_LT(quaternionDistance(q2, t), 1e-9);
  EXPECT_DOUBLE_EQ(back.roll, 0.0);
}

TEST(PoseMath, UnnormalisedQuaternionIsNormalised)
{
  const Rpy back = rpyFromQuaternion({ 0, 0, 2 * std::sin(0.25), 2 * std::cos(0.25) });
  EXPECT_NEAR(back.yaw, 0.5, 1e-12);
}

TEST(CalibrateCommand, OnlyJsonAndResultsByDefault)
{
  CalibrateOptions o;
  o.json_file = "/data/dataset.json";
  o.results_file = "/tmp/r.json";
  EXPECT_EQ(calibrateArguments(o), (QStringList{ "-json", "/data/dataset.json", "-rf", "/tmp/r.json" }));
}

TEST(CalibrateCommand, EveryOptionInListingOrder)
{
  CalibrateOptions o;
  o.json_file = "/d.json";
  o.verbose = o.view_optimization = o.ros_visualization = o.show_images = o.optimize_intrinsics = true;
  o.use_sample_residuals = true;
  o.sample_residuals = 3;
  o.use_sample_seed = true;
  o.sample_seed = 17;
  o.all_joints_fixed = o.use_incomplete_collections = o.remove_partial_detections = true;
  o.use_noisy_initial_guess = true;
  o.noise_translation_m = 0.1;
  o.noise_rotation_rad = 0.05;
  o.use_sensor_selection = true;
  o.selected_sensors = QStringList{ "hand_camera", "lidar3d" };
  o.use_collection_range = true;
  o.collection_min = 2;
  o.collection_max = 15;
  o.use_output_xacro = true;
  o.output_xacro = "/o/robot.urdf.xacro";
  o.use_output_json = true;
  o.output_json = "/o/d.json";
  o.initial_pose_ghost = o.phased = true;
  o.use_loss = true;
  o.loss = "huber";
  const QStringList expected{ "-json", "/d.json", "-v", "-vo", "-rv", "-si", "-oi", "-sr", "3", "-ss", "17",
                              "-ajf", "-uic", "-rpd", "-nig", "0.1", "0.05", "-ssf", "hand_camera,lidar3d",
                              "-csf", "2-15", "-ox", "/o/robot.urdf.xacro", "-oj", "/o/d.json", "-ipg",
                              "-phased", "-loss", "huber" };
  EXPECT_EQ(calibrateArguments(o), expected);
}

TEST(CalibrateCommand, EnabledOutputWithoutPathIsLeftOut)
{
  CalibrateOptions o;
  o.json_file = "/d.json";
  o.use_output_xacro = true;  // no path typed yet: do not pass a dangling -ox
  EXPECT_FALSE(calibrateArguments(o).contains("-ox"));
}

TEST(CalibrateCommand, DisplayQuotesSelectionsAndUnsafeArguments)
{
  const QString line = commandLineForDisplay(
      "rosrun", { "atom_rviz_calibration", "calibrate", "-json", "/my data/d.json", "-csf", "0-5", "-ssf", "a,b", "-ox",
                  "/o/it's.urdf" });
  EXPECT_EQ(line, "rosrun atom_rviz_calibration calibrate -json '/my data/d.json' -csf \"0-5\" -ssf \"a,b\" -ox "
                  "'/o/it'\\''s.urdf'");
}

TEST(CalibrateCommand, EmptyJsonIsVisiblyEmpty)
{
  EXPECT_EQ(quoteForDisplay(""), "''");
}

TEST(CalibrateCommand, HelpCoversEveryFlagOnce)
{
  QStringList flags;
  for (const auto& h : calibrateFlagHelp())
  {
    EXPECT_FALSE(flags.contains(h.flag)) << h.flag.toStdString();
    EXPECT_FALSE(h.description.isEmpty()) << h.flag.toStdString();
    flags << h.flag;
  }
  for (const char* f : { "-json", "-v", "-vo", "-rv", "-si", "-oi", "-sr", "-ss", "-ajf", "-uic", "-rpd", "-nig",
                         "-ssf", "-csf", "-ox", "-oj", "-ipg", "-phased", "-loss", "-rf" })
    EXPECT_TRUE(flags.contains(f)) << f;
}

TEST(DatasetSummary, CountsDetectionsAndPointsPerSensor)
{
  const QByteArray json = R"({
    "_metadata": {"version": "3.0", "collections_count": 2, "dataset_file": "/data/ds/dataset.json"},
    "collections": {
      "001": {"labels": {"pattern_1": {
          "hand_camera": {"detected": true, "idxs": [{"id": 0, "x": 1, "y": 2}, {"id": 1, "x": 3, "y": 4}]},
          "lidar3d": {"detected": false, "idxs": []}}}},
      "000": {"labels": {"pattern_1": {
          "hand_camera": {"detected": true, "idxs": [{"id": 0, "x": 1, "y": 2}]},
          "lidar3d": {"detected": true, "idxs": [5, 6, 7], "idxs_limit_points": [5]}}}}
    }})";
  const DatasetSummary s = summariseDataset(json);
  ASSERT_TRUE(s.ok) << s.error.toStdString();
  EXPECT_EQ(s.dataset_path, "/data/ds/dataset.json");
  ASSERT_EQ(s.collections.size(), 2);
  EXPECT_EQ(s.collections[0].name, "000");  // sorted
  EXPECT_EQ(s.collections[1].name, "001");
  ASSERT_EQ(s.collections[0].labels.size(), 2);
  const SensorLabelSummary& lidar = s.collections[0].labels[1];
  EXPECT_EQ(lidar.sensor, "lidar3d");
  EXPECT_TRUE(lidar.detected);
  EXPECT_EQ(lidar.num_points, 3);
  EXPECT_FALSE(s.collections[1].labels[1].detected);
  EXPECT_EQ(s.collections[1].labels[0].num_points, 2);
  EXPECT_EQ(s.patterns, QStringList{ "pattern_1" });
}

TEST(DatasetSummary, LongNamesSortAfterShortOnes)
{
  const DatasetSummary s = summariseDataset(R"({"collections": {"1000": {}, "999": {}, "002": {}}})");
  ASSERT_TRUE(s.ok);
  ASSERT_EQ(s.collections.size(), 3);
  EXPECT_EQ(s.collections[0].name, "002");
  EXPECT_EQ(s.collections[2].name, "1000");
}

TEST(DatasetSummary, InvalidJsonSaysWhy)
{
  const DatasetSummary s = summariseDataset("{not json");
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(s.error.contains("not a JSON object")) << s.error.toStdString();
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
