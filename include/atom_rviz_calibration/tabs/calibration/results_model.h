#pragma once

#include <QByteArray>
#include <QJsonValue>
#include <QMap>
#include <QString>
#include <QStringList>
#include <QVector>

namespace atom_rviz_calibration
{
/** @brief calibrate's verdict (results JSON `verdict`, or inferred from `status` / `exit_code`). */
enum class Verdict
{
  Converged,              ///< exit 0
  ConvergedWithOutliers,  ///< exit 3: gross residuals remain
  Failed,                 ///< exit 1 (solve / export failed) or 2 (bad input or flags)
  Stopped,                ///< exit 130
  Unknown                 ///< no results
};

/** @brief One sensor's row of the results. Numbers are NaN when the file has none. */
struct SensorResult
{
  QString name;
  QString modality;
  QString units;                 ///< "px" or "m"
  double rms_per_point = 0;      ///< cameras: sqrt(mean(dx² + dy²)), OpenCV's reprojection error
  double rms_per_coordinate = 0;  ///< cameras: per coordinate (per point / √2); LiDAR: equal to per point
  double noise_estimated = 0;    ///< σ estimated from the residuals
  double noise_configured = 0;   ///< σ given (-rgb_sigma / -lidar_sigma)
  double sigma_t_mm = 0, sigma_r_deg = 0;
  double error_t_mm = 0, error_r_deg = 0;  ///< against the ground truth (NaN without -gt)
  int n_residuals = 0;
  int n_detections = -1;  ///< -1: not in the file
  int n_rejected = 0;
  bool anchored = false;
};

/** @brief A detection (collection × sensor) named by the results: rejected or an outlier. */
struct DetectionResult
{
  QString collection;
  QString sensor;
  double normalised_rms = 0;  ///< in σ
  double rms = 0;
  QString units;
  int round = 0;     ///< rejection round (rejected only)
  bool gross = false;  ///< outliers: beyond the threshold (named in the status)
  QString reason;
};

/** @brief What the Calibration tab shows of calibrate's results file (-rf). */
struct CalibrationResults
{
  bool ok = false;
  QString error;  ///< why the file could not be read (when !ok)
  Verdict verdict = Verdict::Unknown;
  QString verdict_token;  ///< as in the file ("converged", …; inferred for older files)
  QString status;         ///< text for people; lists the outlier collections for converged_with_outliers
  QString message;
  int exit_code = -1;     ///< -1: not in the file
  int iterations = 0;
  double elapsed = 0;
  QString noise_estimation;  ///< "estimated" | "configured" | ""
  double threshold_sigma = 0;
  QVector<SensorResult> sensors;
  QVector<DetectionResult> rejected;
  QVector<DetectionResult> outliers;
  QMap<QString, QString> dropped;  ///< collection -> why calibrate left it out
  QString output_urdf, output_json;
  QMap<QString, QString> output_errors;  ///< "urdf" / "json" -> why it was not written

  /** @brief True when the sensors have an error against a ground truth. */
  bool hasErrors() const;
};

/** @brief The verdict of a results file's `verdict` token, else its `status` text, else its exit code. */
Verdict verdictOf(const QString& token, const QString& status, int exit_code);
/** @brief "converged", "converged with outliers", "failed", "stopped" or "no result". */
QString verdictWords(Verdict v);

/** @brief Parse calibrate's results JSON (keys of older calibrates are read too). */
CalibrationResults parseResults(const QByteArray& json);

}  // namespace atom_rviz_calibration
