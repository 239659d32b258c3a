#pragma once

#include <QString>
#include <QStringList>
#include <QVector>

namespace atom_rviz_calibration
{
/**
 * @brief Everything the Calibration tab lets the user set for one `calibrate` run.
 *
 * Plain data, no widgets: the tab snapshots its table into one of these, and
 * calibrateArguments() turns it into the argument list (no shell is involved).
 */
struct CalibrateOptions
{
  QString json_file;  ///< -json: input dataset.json (required)
  bool verbose = false;                 ///< -v
  bool view_optimization = false;       ///< -vo
  bool ros_visualization = false;       ///< -rv
  bool show_images = false;             ///< -si
  bool optimize_intrinsics = false;     ///< -oi
  bool use_sample_residuals = false;    ///< -sr N
  int sample_residuals = 1;
  bool use_sample_seed = false;         ///< -ss SEED
  int sample_seed = 0;
  bool all_joints_fixed = false;        ///< -ajf
  bool use_incomplete_collections = false;  ///< -uic
  bool remove_partial_detections = false;   ///< -rpd
  bool use_noisy_initial_guess = false;     ///< -nig T R
  double noise_translation_m = 0.1;
  double noise_rotation_rad = 0.1;
  bool use_sensor_selection = false;    ///< -ssf "a,b"
  QStringList selected_sensors;
  bool use_collection_range = false;    ///< -csf "MIN-MAX"
  int collection_min = 0;
  int collection_max = 0;
  bool use_output_xacro = false;        ///< -ox FILE
  QString output_xacro;
  bool use_output_json = false;         ///< -oj FILE
  QString output_json;
  bool initial_pose_ghost = false;      ///< -ipg
  bool phased = false;                  ///< -phased
  bool use_loss = false;                ///< -loss {linear,huber,soft_l1}
  QString loss = QStringLiteral("linear");
  QString results_file;                 ///< -rf FILE (always passed when not empty)
};

/** @brief One row of the argument help: the flag, its value syntax and what it does. */
struct CalibrateFlagHelp
{
  QString flag;
  QString syntax;
  QString description;
};

/** @brief Help for every flag the tab offers, in table order. */
const QVector<CalibrateFlagHelp>& calibrateFlagHelp();

/** @brief The calibrate arguments (after `rosrun atom_rviz_calibration calibrate`), one per element. */
QStringList calibrateArguments(const CalibrateOptions& options);

/**
 * @brief A copy-pasteable shell line for `program args...`.
 *
 * Arguments that are not plain words are single-quoted; the values of -csf and -ssf are always
 * double-quoted (they never hold characters the shell would expand, see quoteForDisplay()).
 */
QString commandLineForDisplay(const QString& program, const QStringList& args);

/** @brief Quote one argument for display: as is if it is a plain word, else shell-safe quoted. */
QString quoteForDisplay(const QString& arg, bool force_quotes = false);

}  // namespace atom_rviz_calibration
