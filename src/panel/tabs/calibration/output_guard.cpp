#include "atom_rviz_calibration/tabs/calibration/output_guard.h"

#include <QCoreApplication>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>

#include <cstdio>

namespace atom_rviz_calibration
{
namespace
{
/** "robot_calibrated.urdf.xacro" -> {"robot_calibrated", ".urdf.xacro"} */
void split(const QString& file_name, QString* stem, QString* suffix)
{
  const int dot = file_name.indexOf(QLatin1Char('.'), 1);
  *stem = dot < 0 ? file_name : file_name.left(dot);
  *suffix = dot < 0 ? QString() : file_name.mid(dot);
}

bool replaceFile(const QString& from, const QString& to)
{
  // rename(2) replaces the target atomically (same folder, so the same file system).
  return std::rename(QFile::encodeName(from).constData(), QFile::encodeName(to).constData()) == 0;
}
}  // namespace

QString OutputGuard::outliersPath(const QString& target)
{
  const QFileInfo info(target);
  QString stem, suffix;
  split(info.fileName(), &stem, &suffix);
  return info.dir().filePath(stem + QStringLiteral(".with_outliers") + suffix);
}

QStringList OutputGuard::prepare(const QStringList& args, const QString& flag)
{
  target_.clear();
  temp_.clear();
  const int i = args.indexOf(flag);
  if (i < 0 || i + 1 >= args.size())
    return args;
  const QFileInfo target(args[i + 1]);
  target_ = target.absoluteFilePath();
  target_existed_ = target.exists();
  temp_ = target.absoluteDir().filePath(QStringLiteral(".%1.partial-%2-%3")
                                            .arg(target.fileName())
                                            .arg(QCoreApplication::applicationPid())
                                            .arg(QDateTime::currentMSecsSinceEpoch()));
  // Keep the name's ending: calibrate writes xacro or URDF after it.
  QString stem, suffix;
  split(target.fileName(), &stem, &suffix);
  temp_ += suffix;
  QStringList out = args;
  out[i + 1] = temp_;
  return out;
}

OutputGuard::Note OutputGuard::finish(Verdict verdict)
{
  Note note;
  if (target_.isEmpty())
    return note;
  const bool written = QFileInfo(temp_).isFile();
  const QString kept = target_existed_ ? QStringLiteral("%1 was left as it was").arg(target_)
                                       : QStringLiteral("%1 was not written").arg(target_);
  if (verdict == Verdict::Converged && written)
  {
    if (replaceFile(temp_, target_))
      note.text = QStringLiteral("Calibrated description written to %1%2.")
                      .arg(target_, target_existed_ ? QStringLiteral(" (the previous one replaced)") : QString());
    else
    {
      note = { QStringLiteral("Could not move the calibrated description into place (%1); it is in %2.").arg(target_, temp_),
               true };
      return note;
    }
  }
  else if (verdict == Verdict::ConvergedWithOutliers && written)
  {
    const QString aside = outliersPath(target_);
    const bool moved = replaceFile(temp_, aside);
    note = { QStringLiteral("Converged with outliers: %1; this result's description is in %2.")
                 .arg(kept, moved ? aside : temp_),
             true };
  }
  else
  {
    QFile::remove(temp_);
    const QString why = verdict == Verdict::Stopped ? QStringLiteral("the run was stopped")
                        : verdict == Verdict::Converged ? QStringLiteral("calibrate wrote no description")
                                                        : QStringLiteral("the run failed");
    note = { QStringLiteral("%1: %2.").arg(why, kept), true };
    note.text[0] = note.text[0].toUpper();
  }
  temp_.clear();
  return note;
}

}  // namespace atom_rviz_calibration
