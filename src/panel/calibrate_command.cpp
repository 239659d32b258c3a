#include "atom_rviz_calibration/calibrate_command.h"

#include <QRegularExpression>

namespace atom_rviz_calibration
{
const QVector<CalibrateFlagHelp>& calibrateFlagHelp()
{
  static const QVector<CalibrateFlagHelp> help = {
    { "-json", "FILE", "Input dataset (dataset.json written by collect_data). Required." },
    { "-v", "", "Be verbose." },
    { "-vo", "", "View optimization: print the per-iteration table (the plots here are always live)." },
    { "-rv", "", "ROS visualization: accepted for ATOM compatibility; not supported (no effect)." },
    { "-si", "", "Show images for each camera: accepted; not supported (no effect)." },
    { "-oi", "", "Optimize intrinsics: add camera intrinsics and distortion to the optimization." },
    { "-sr", "N", "Sample residuals: keep every N-th LiDAR point (the command also takes a fraction in (0, 1])." },
    { "-ss", "SEED", "Sampling seed (integer)." },
    { "-ajf", "", "All joints fixed: accepted for ATOM compatibility (each collection's transforms are always used)." },
    { "-uic", "", "Use incomplete collections (without a detection for every sensor)." },
    { "-rpd", "", "Remove partial detections: drop camera detections that do not contain every corner." },
    { "-nig", "T R", "Noisy initial guess: add T metres / R radians of noise to the initial atomic transforms." },
    { "-ssf", "\"a,b\"", "Sensor selection: only the listed sensors take part in the optimization." },
    { "-csf", "\"MIN-MAX\"", "Collection selection: only collections MIN..MAX (inclusive) are used." },
    { "-ox", "FILE", "Output xacro/URDF with the calibrated transforms." },
    { "-oj", "FILE", "Output json: the dataset with the optimized transforms." },
    { "-ipg", "", "Initial pose ghost: accepted; not supported (no effect)." },
    { "-phased", "", "Phased execution: accepted; not supported (no effect)." },
    { "-loss", "NAME", "Robust loss: linear, huber or soft_l1." },
    { "-rf", "FILE", "Results file (json) the panel reads the results table from; the panel always passes one." },
  };
  return help;
}

QStringList calibrateArguments(const CalibrateOptions& o)
{
  QStringList a;
  a << "-json" << o.json_file;
  if (o.verbose)
    a << "-v";
  if (o.view_optimization)
    a << "-vo";
  if (o.ros_visualization)
    a << "-rv";
  if (o.show_images)
    a << "-si";
  if (o.optimize_intrinsics)
    a << "-oi";
  if (o.use_sample_residuals)
    a << "-sr" << QString::number(o.sample_residuals);
  if (o.use_sample_seed)
    a << "-ss" << QString::number(o.sample_seed);
  if (o.all_joints_fixed)
    a << "-ajf";
  if (o.use_incomplete_collections)
    a << "-uic";
  if (o.remove_partial_detections)
    a << "-rpd";
  if (o.use_noisy_initial_guess)
    a << "-nig" << QString::number(o.noise_translation_m, 'g', 6) << QString::number(o.noise_rotation_rad, 'g', 6);
  if (o.use_sensor_selection)
    a << "-ssf" << o.selected_sensors.join(',');
  if (o.use_collection_range)
    a << "-csf" << QStringLiteral("%1-%2").arg(o.collection_min).arg(o.collection_max);
  if (o.use_output_xacro && !o.output_xacro.isEmpty())
    a << "-ox" << o.output_xacro;
  if (o.use_output_json && !o.output_json.isEmpty())
    a << "-oj" << o.output_json;
  if (o.initial_pose_ghost)
    a << "-ipg";
  if (o.phased)
    a << "-phased";
  if (o.use_loss)
    a << "-loss" << o.loss;
  if (!o.results_file.isEmpty())
    a << "-rf" << o.results_file;
  return a;
}

QString quoteForDisplay(const QString& arg, bool force_quotes)
{
  static const QRegularExpression plain(QStringLiteral("^[A-Za-z0-9_,.:/=+@%-]+$"));
  const bool is_plain = plain.match(arg).hasMatch();
  if (is_plain && !force_quotes)
    return arg;
  if (is_plain)
    return QLatin1Char('"') + arg + QLatin1Char('"');
  QString escaped = arg;
  escaped.replace(QLatin1Char('\''), QStringLiteral("'\\''"));
  return QLatin1Char('\'') + escaped + QLatin1Char('\'');
}

QString commandLineForDisplay(const QString& program, const QStringList& args)
{
  QStringList parts{ quoteForDisplay(program) };
  for (int i = 0; i < args.size(); ++i)
  {
    const bool selection_value = i > 0 && (args[i - 1] == "-csf" || args[i - 1] == "-ssf");
    parts << quoteForDisplay(args[i], selection_value);
  }
  return parts.join(QLatin1Char(' '));
}

}  // namespace atom_rviz_calibration
