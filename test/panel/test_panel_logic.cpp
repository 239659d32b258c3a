// Pure logic of the panel (no ROS master, no widgets): rotation maths, calibrate's flags and the
// argument list built from them, the displayed command line, the dataset summary the Collect
// Data tree is built from.
#include <gtest/gtest.h>

#include <QByteArray>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QString>
#include <QStringList>

#include <cmath>
#include <random>

#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>

#include "atom_rviz_calibration/common/calibrate_flags.h"
#include "atom_rviz_calibration/common/command_line.h"
#include "atom_rviz_calibration/common/dataset_summary.h"
#include "atom_rviz_calibration/common/pose_math.h"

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

// ------------------------------------------------------------------ calibrate's flags

namespace
{
QJsonObject fakeDescription()
{
  QFile f(QStringLiteral(ATOM_PANEL_TEST_DIR "/fake_calibrate_flags.json"));
  EXPECT_TRUE(f.open(QIODevice::ReadOnly)) << "no " << f.fileName().toStdString();
  return QJsonDocument::fromJson(f.readAll()).object();
}

FlagSet fakeFlags()
{
  FlagSet flags;
  QString error;
  QStringList warnings;
  EXPECT_TRUE(parseFlagSet(fakeDescription(), &flags, &error, &warnings)) << error.toStdString();
  EXPECT_TRUE(warnings.isEmpty()) << warnings.join("; ").toStdString();
  return flags;
}

QString parseError(const QJsonObject& json, QStringList* warnings = nullptr)
{
  FlagSet flags;
  QString error;
  QStringList w;
  EXPECT_FALSE(parseFlagSet(json, &flags, &error, &w));
  if (warnings)
    *warnings = w;
  return error;
}
}  // namespace

TEST(CalibrateFlags, DescriptionIsReadInGroupOrder)
{
  const FlagSet flags = fakeFlags();
  ASSERT_GE(flags.flags.size(), 10);
  QStringList groups;
  for (const Flag& f : flags.flags)
    if (groups.isEmpty() || groups.last() != f.group)
      groups << f.group;
  EXPECT_EQ(groups, (QStringList{ "input", "selection", "solver", "noise", "output" }));
  EXPECT_EQ(flags.groupTitle("noise"), "Noise model");
  const Flag* json = flags.find(kDatasetDest);
  ASSERT_NE(json, nullptr);
  EXPECT_EQ(json->name, "-json");
  EXPECT_TRUE(json->required);
  ASSERT_NE(flags.find(kResultsFileDest), nullptr);
  EXPECT_EQ(flags.find(kResultsFileDest)->name, "-rf");
  for (const char* gone : { "ros_visualization", "show_images", "initial_pose_ghost", "phased_execution", "all_joints_fixed" })
    EXPECT_EQ(flags.find(gone), nullptr) << gone;
}

TEST(CalibrateFlags, ValuesPrefillWithTheSuggestionElseTheDefault)
{
  const FlagSet flags = fakeFlags();
  const Flag* sr = flags.find("sample_residuals");
  ASSERT_NE(sr, nullptr);
  EXPECT_EQ(sr->type, "float");
  EXPECT_TRUE(sr->values[0].has_min && sr->values[0].min_exclusive);
  EXPECT_FALSE(sr->values[0].has_max);
  EXPECT_EQ(sr->initialText(0), "0.5");
  const Flag* nig = flags.find("noisy_initial_guess");
  ASSERT_NE(nig, nullptr);
  ASSERT_EQ(nig->values.size(), 2);
  EXPECT_EQ(nig->values[0].unit, "m");
  EXPECT_EQ(nig->values[1].unit, "rad");
  EXPECT_EQ(nig->syntax(), nig->values[0].metavar + " " + nig->values[1].metavar);
  const Flag* mi = flags.find("max_iterations");
  ASSERT_NE(mi, nullptr);
  EXPECT_EQ(mi->initialText(0), "200");  // an integer stays an integer
  EXPECT_TRUE(mi->valueSummary().contains("default 100")) << mi->valueSummary().toStdString();
  const Flag* loss = flags.find("loss");
  ASSERT_NE(loss, nullptr);
  EXPECT_EQ(loss->values[0].choices, (QStringList{ "linear", "huber", "soft_l1" }));
  EXPECT_EQ(flags.find(kDatasetDest)->initialText(0), "");  // no default, no suggestion
  EXPECT_TRUE(flags.find("verbose")->isBool());
}

TEST(CalibrateFlags, OnlyTheDatasetAndTheResultsFileByDefault)
{
  const FlagSet flags = fakeFlags();
  FlagStates states;
  states[kDatasetDest] = { false, { "/data/dataset.json" } };  // required: passed even when not "on"
  states["sample_seed"] = { false, { "17" } };                 // off: left out
  EXPECT_EQ(buildCalibrateArguments(flags, states, "/tmp/r.json"),
            (QStringList{ "-json", "/data/dataset.json", "-rf", "/tmp/r.json" }));
  EXPECT_TRUE(missingRequiredFlags(flags, states).isEmpty());
  EXPECT_EQ(missingRequiredFlags(flags, {}), QStringList{ "-json" });
}

TEST(CalibrateFlags, FlagsThatAreOnFollowTheDisplayOrder)
{
  const FlagSet flags = fakeFlags();
  FlagStates states;
  states[kDatasetDest] = { true, { "/d.json" } };
  states["verbose"] = { true, {} };
  states["noisy_initial_guess"] = { true, { "0.1", "0.05" } };
  states["collection_selection_function"] = { true, { "0-9 !7" } };
  states["sample_residuals"] = { true, { "0.5" } };
  states["output_xacro"] = { true, { "/o/robot.urdf.xacro" } };
  states[kResultsFileDest] = { true, { "/elsewhere.json" } };  // never taken from the table
  const QStringList expected{ "-json", "/d.json", "-csf", "0-9 !7", "-sr", "0.5", "-nig", "0.1", "0.05",
                              "-ox", "/o/robot.urdf.xacro", "-v", "-rf", "/r.json" };
  EXPECT_EQ(buildCalibrateArguments(flags, states, "/r.json"), expected);
}

TEST(CalibrateFlags, ValuedFlagWithoutItsValueIsLeftOut)
{
  const FlagSet flags = fakeFlags();
  FlagStates states;
  states[kDatasetDest] = { true, { "/d.json" } };
  states["output_xacro"] = { true, { "  " } };  // on, but no path typed yet: no dangling -ox
  states["noisy_initial_guess"] = { true, { "0.1" } };  // one of its two values missing
  const QStringList args = buildCalibrateArguments(flags, states, {});
  EXPECT_FALSE(args.contains("-ox"));
  EXPECT_FALSE(args.contains("-nig"));
  EXPECT_FALSE(args.contains("-rf")) << "no results file given: none passed";
}

TEST(CalibrateFlags, MalformedDescriptionsNameWhatIsWrong)
{
  QJsonObject json = fakeDescription();
  json.remove("flags");
  EXPECT_TRUE(parseError(json).contains("\"flags\"")) << parseError(json).toStdString();

  json = fakeDescription();
  json["format"] = 2;
  EXPECT_TRUE(parseError(json).contains("format 2")) << parseError(json).toStdString();

  json = fakeDescription();
  QJsonArray flags = json["flags"].toArray();
  QJsonObject sr;
  for (int i = 0; i < flags.size(); ++i)
    if (flags[i].toObject()["name"] == "-sr")
    {
      sr = flags[i].toObject();
      sr.remove("dest");
      flags[i] = sr;
    }
  json["flags"] = flags;
  const QString no_dest = parseError(json);
  EXPECT_TRUE(no_dest.contains("-sr") && no_dest.contains("\"dest\"")) << no_dest.toStdString();

  json = fakeDescription();
  json["flags"] = QJsonArray();
  EXPECT_TRUE(parseError(json).contains("no flags"));

  // What the process runner hands over when calibrate printed no JSON at all.
  EXPECT_EQ(parseError(QJsonObject{ { "ok", false }, { "error", "calibrate exited with code 1" } }),
            "calibrate exited with code 1");
}

TEST(CalibrateFlags, UnknownValueTypeIsEditedAsTextWithAWarning)
{
  QJsonObject json = fakeDescription();
  QJsonArray flags = json["flags"].toArray();
  QJsonObject first = flags[0].toObject();
  QJsonArray values = first["values"].toArray();
  QJsonObject v = values[0].toObject();
  v["type"] = "colour";
  values[0] = v;
  first["values"] = values;
  flags[0] = first;
  json["flags"] = flags;
  FlagSet out;
  QString error;
  QStringList warnings;
  ASSERT_TRUE(parseFlagSet(json, &out, &error, &warnings)) << error.toStdString();
  ASSERT_EQ(warnings.size(), 1);
  EXPECT_TRUE(warnings[0].contains("colour")) << warnings[0].toStdString();
  EXPECT_EQ(out.flags[0].values[0].type, "string");
}

TEST(CommandLine, DisplayQuotesSelectionsAndUnsafeArguments)
{
  const QString line = commandLineForDisplay(
      "rosrun",
      { "atom_rviz_calibration", "calibrate", "-json", "/my data/d.json", "-csf", "0-5", "-ssf", "a,b", "-sr", "0.5",
        "-ox", "/o/it's.urdf" },
      { "-csf", "-ssf" });
  EXPECT_EQ(line, "rosrun atom_rviz_calibration calibrate -json '/my data/d.json' -csf \"0-5\" -ssf \"a,b\" -sr 0.5 "
                  "-ox '/o/it'\\''s.urdf'");
  EXPECT_EQ(commandLineForDisplay("calibrate", { "-csf", "0-9 !7" }, { "-csf" }), "calibrate -csf '0-9 !7'");
}

TEST(CommandLine, EmptyArgumentIsVisiblyEmpty)
{
  EXPECT_EQ(quoteForDisplay(""), "''");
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
