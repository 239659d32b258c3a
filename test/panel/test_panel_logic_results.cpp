// Pure logic of the trust parts of the panel (no master, no widgets): calibrate's results file as
// the Calibration tab reads it, the readiness lights, the dataset's partial and incomplete
// collections, a ground truth beside a dataset, and the guard of the calibrated description.
#include <gtest/gtest.h>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include <cmath>

#include "atom_rviz_calibration/common/dataset_summary.h"
#include "atom_rviz_calibration/tabs/calibration/output_guard.h"
#include "atom_rviz_calibration/tabs/calibration/results_model.h"
#include "atom_rviz_calibration/tabs/collect_data/readiness_view.h"

using namespace atom_rviz_calibration;

namespace
{
// The abridged example of calibrate's results (one camera, one LiDAR, one rejected detection).
const char* kResults = R"json({
 "status": "converged", "verdict": "converged", "exit_code": 0,
 "message": "converged after 54 iterations; rejected 1 outlier detection: 007 hand_camera (151σ)",
 "iterations": 54, "elapsed": 3.2,
 "rejection": {"enabled": true, "threshold_sigma": 10.0, "rounds": 1},
 "rejected": [{"collection": "007", "sensor": "hand_camera", "rms": 86.36, "units": "px", "normalised_rms": 151.5,
               "n_residuals": 176, "n_above_3sigma": 164, "round": 1,
               "reason": "normalised RMS 151.5 > 10 (robust noise 0.57 px)"}],
 "noise_estimation": "estimated", "outliers": [],
 "dropped_collections": {"003": "incomplete: not detected by lidar2d"},
 "outputs": {"urdf": "/tmp/c.urdf", "json": null, "errors": {}},
 "sensors": {
  "world_camera": {"modality": "rgb", "units": "px", "rms": 0.4914, "rms_per_coordinate": 0.4914,
                   "rms_per_point": 0.695, "n_residuals": 4236, "anchored": false, "noise_sigma": 0.4943,
                   "noise_sigma_configured": 0.5, "noise_sigma_estimated": 0.4943, "n_detections": 26,
                   "n_rejected": 0, "sigma_translation_mm": 0.4482, "sigma_rotation_deg": 0.01681,
                   "error_translation_mm": null, "error_rotation_deg": null},
  "lidar3d": {"modality": "lidar3d", "units": "m", "rms": 0.009925, "rms_per_coordinate": 0.009925,
              "rms_per_point": 0.009925, "n_residuals": 22593, "anchored": false, "noise_sigma": 0.01001,
              "noise_sigma_configured": 0.01, "noise_sigma_estimated": 0.01001, "n_detections": 26, "n_rejected": 1,
              "sigma_translation_mm": 0.7455, "sigma_rotation_deg": 0.03284,
              "error_translation_mm": 1.5, "error_rotation_deg": 0.02}}
})json";

QString read(const QString& path)
{
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

void write(const QString& path, const QByteArray& text)
{
  QDir().mkpath(QFileInfo(path).absolutePath());
  QFile f(path);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(text);
}
}  // namespace

TEST(ResultsModel, ReadsTheVerdictNoiseRmsAndWhatWasLeftOut)
{
  const CalibrationResults r = parseResults(kResults);
  ASSERT_TRUE(r.ok) << r.error.toStdString();
  EXPECT_EQ(r.verdict, Verdict::Converged);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.iterations, 54);
  EXPECT_DOUBLE_EQ(r.threshold_sigma, 10.0);
  ASSERT_EQ(r.sensors.size(), 2);
  const SensorResult& cam = r.sensors[1].name == "world_camera" ? r.sensors[1] : r.sensors[0];
  EXPECT_DOUBLE_EQ(cam.rms_per_point, 0.695);
  EXPECT_DOUBLE_EQ(cam.rms_per_coordinate, 0.4914);
  EXPECT_DOUBLE_EQ(cam.noise_estimated, 0.4943);
  EXPECT_DOUBLE_EQ(cam.noise_configured, 0.5);
  EXPECT_TRUE(std::isnan(cam.error_t_mm));
  EXPECT_TRUE(r.hasErrors()) << "lidar3d has an error against the truth";
  ASSERT_EQ(r.rejected.size(), 1);
  EXPECT_EQ(r.rejected[0].collection, "007");
  EXPECT_DOUBLE_EQ(r.rejected[0].normalised_rms, 151.5);
  EXPECT_EQ(r.rejected[0].round, 1);
  EXPECT_EQ(r.dropped.value("003"), "incomplete: not detected by lidar2d");
  EXPECT_EQ(r.output_urdf, "/tmp/c.urdf");
}

TEST(ResultsModel, VerdictFromTheTokenElseTheStatusElseTheExitCode)
{
  EXPECT_EQ(verdictOf("converged_with_outliers", "converged with outliers: 007 (hand_camera 152σ)", 3),
            Verdict::ConvergedWithOutliers);
  EXPECT_EQ(verdictOf("stopped", "stopped", 130), Verdict::Stopped);
  EXPECT_EQ(verdictOf("failed", "failed", 2), Verdict::Failed);
  // An older calibrate: no token, no exit code.
  EXPECT_EQ(verdictOf("", "converged", -1), Verdict::Converged);
  EXPECT_EQ(verdictOf("", "converged with outliers: 012 (lidar3d 14σ)", -1), Verdict::ConvergedWithOutliers);
  EXPECT_EQ(verdictOf("", "converged", 3), Verdict::ConvergedWithOutliers) << "exit code 3 is never plain converged";
  EXPECT_EQ(verdictOf("", "did not converge in 100 iterations", 1), Verdict::Failed);
  EXPECT_EQ(verdictOf("", "", -1), Verdict::Unknown);
  const CalibrationResults failed = parseResults(R"({"status": "failed", "verdict": "failed", "exit_code": 2,
    "message": "-json: dataset.json does not exist", "iterations": 0, "elapsed": 0.0, "sensors": {},
    "collections": {}, "outliers": [], "rejected": [], "outputs": {"urdf": null, "json": null, "errors": {}}})");
  ASSERT_TRUE(failed.ok);
  EXPECT_EQ(failed.verdict, Verdict::Failed);
  EXPECT_TRUE(failed.sensors.isEmpty());
  EXPECT_FALSE(parseResults("{not json").ok);
}

TEST(Readiness, LightsFromDetectedStillFresh)
{
  EXPECT_EQ(lightOf(true, true, true), Light::Ready);
  EXPECT_EQ(lightOf(true, false, true), Light::Blocked) << "moving";
  EXPECT_EQ(lightOf(true, true, false), Light::Blocked) << "stale";
  EXPECT_EQ(lightOf(false, false, true), Light::NotDetected) << "no veto, but the collection is incomplete";
  EXPECT_EQ(lightOf(false, false, false), Light::Blocked);
}

TEST(DatasetSummary, PartialCameraDetectionsAndIncompleteCollections)
{
  const DatasetSummary d = summariseDataset(R"({
    "sensors": {"cam": {"modality": "rgb"}, "lidar": {"modality": "lidar3d"}},
    "patterns": {"pattern_1": {"corners": [{"id": 0}, {"id": 1}, {"id": 2}]}},
    "collections": {
      "000": {"labels": {"pattern_1": {"cam": {"detected": true, "idxs": [{"id": 0}, {"id": 1}, {"id": 2}]},
                                        "lidar": {"detected": true, "idxs": [4, 5]}}}},
      "001": {"labels": {"pattern_1": {"cam": {"detected": true, "idxs": [{"id": 0}, {"id": 2}]},
                                        "lidar": {"detected": false, "idxs": []}}}},
      "002": {"labels": {"pattern_1": {"cam": {"detected": false, "idxs": []}}}}}})");
  ASSERT_TRUE(d.ok) << d.error.toStdString();
  EXPECT_EQ(d.sensors, (QStringList{ "cam", "lidar" }));
  ASSERT_EQ(d.collections.size(), 3);
  EXPECT_FALSE(d.collections[0].dropped());
  EXPECT_FALSE(d.collections[0].anyPartial());
  EXPECT_EQ(d.collections[0].detected_count, 2);
  EXPECT_TRUE(d.collections[1].labels[0].partial);
  EXPECT_EQ(d.collections[1].labels[0].expected_points, 3);
  EXPECT_EQ(d.collections[1].missing, QStringList{ "lidar" });
  EXPECT_EQ(d.collections[2].missing, (QStringList{ "cam", "lidar" })) << "a sensor without a label is missing too";
  EXPECT_EQ(d.collections[2].detected_count, 0);
}

TEST(DatasetSummary, GroundTruthBesideTheDatasetOrInTheDemosSiblingFolder)
{
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString dataset = dir.filePath("run/dataset/dataset.json");
  write(dataset, "{}");
  EXPECT_EQ(findGroundTruth(dataset), QString());
  EXPECT_EQ(findGroundTruth(QString()), QString());
  write(dir.filePath("run/ground_truth/true.urdf"), "<robot/>");
  EXPECT_EQ(findGroundTruth(dataset), dir.filePath("run/ground_truth/true.urdf"));
  write(dir.filePath("run/ground_truth/ground_truth.json"), "{}");
  EXPECT_EQ(findGroundTruth(dataset), dir.filePath("run/ground_truth/ground_truth.json")) << "the JSON first";
  write(dir.filePath("run/dataset/ground_truth.json"), "{}");
  EXPECT_EQ(findGroundTruth(dataset), dir.filePath("run/dataset/ground_truth.json")) << "the dataset's own folder first";
}

TEST(OutputGuard, OnlyAConvergedRunReplacesTheDescription)
{
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString target = dir.filePath("robot_calibrated.urdf.xacro");
  write(target, "previous");
  OutputGuard guard;
  const QStringList args = guard.prepare({ "-json", "d.json", "-ox", target, "-v" }, "-ox");
  ASSERT_EQ(args.size(), 5);
  EXPECT_EQ(args[3], guard.temporary());
  EXPECT_EQ(QFileInfo(guard.temporary()).absolutePath(), dir.path()) << "beside the target: the move is a rename";
  EXPECT_TRUE(guard.temporary().endsWith(".urdf.xacro")) << guard.temporary().toStdString();
  EXPECT_TRUE(QFileInfo(guard.temporary()).fileName().startsWith(".")) << "hidden";

  write(guard.temporary(), "new");
  OutputGuard::Note note = guard.finish(Verdict::Failed);
  EXPECT_EQ(read(target), "previous");
  EXPECT_TRUE(note.warn);
  EXPECT_TRUE(note.text.contains("left as it was")) << note.text.toStdString();
  EXPECT_EQ(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden).size(), 1) << "the failed run's file is removed";

  guard.prepare({ "-ox", target }, "-ox");
  write(guard.temporary(), "with outliers");
  note = guard.finish(Verdict::ConvergedWithOutliers);
  EXPECT_EQ(read(target), "previous");
  EXPECT_EQ(read(dir.filePath("robot_calibrated.with_outliers.urdf.xacro")), "with outliers");
  EXPECT_EQ(OutputGuard::outliersPath(target), dir.filePath("robot_calibrated.with_outliers.urdf.xacro"));

  guard.prepare({ "-ox", target }, "-ox");
  write(guard.temporary(), "good");
  note = guard.finish(Verdict::Converged);
  EXPECT_FALSE(note.warn);
  EXPECT_EQ(read(target), "good");
  EXPECT_TRUE(note.text.contains("previous one replaced")) << note.text.toStdString();

  EXPECT_EQ(guard.prepare({ "-json", "d.json" }, "-ox"), (QStringList{ "-json", "d.json" }));
  EXPECT_TRUE(guard.finish(Verdict::Converged).text.isEmpty()) << "no -ox, nothing to say";
}
