#pragma once

#include <QString>
#include <QStringList>

#include "atom_rviz_calibration/tabs/calibration/results_model.h"

namespace atom_rviz_calibration
{
/**
 * @brief Keeps the calibrated description (-ox) of the last good run: calibrate writes into a
 * hidden file beside the target, which is moved over the target only when the run converged.
 *
 * Converged with outliers: the target is kept and the new description is left beside it
 * (`<name>.with_outliers.<ext>`); failed or stopped: the target is kept and the new file removed.
 */
class OutputGuard
{
public:
  /** @brief What finish() did, in one sentence. */
  struct Note
  {
    QString text;
    bool warn = false;  ///< the target was not (re)written
  };

  /**
   * @brief @p args with the value of @p flag (e.g. "-ox") replaced by a hidden file beside it
   * (unchanged when @p flag is not in @p args); remembers both paths.
   */
  QStringList prepare(const QStringList& args, const QString& flag);
  /** @brief Move, keep or remove the new description after a run whose verdict is @p verdict. */
  Note finish(Verdict verdict);

  QString target() const { return target_; }
  QString temporary() const { return temp_; }
  /** @brief `<dir>/<name>.with_outliers.<ext>` for @p target. */
  static QString outliersPath(const QString& target);

private:
  QString target_;
  QString temp_;
  bool target_existed_ = false;
};

}  // namespace atom_rviz_calibration
