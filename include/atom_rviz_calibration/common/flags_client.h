#pragma once

#include <QObject>

#include <functional>

#include "atom_rviz_calibration/common/calibrate_flags.h"
#include "atom_rviz_calibration/common/tool_client.h"

namespace atom_rviz_calibration
{
/** @brief What `calibrate --describe-flags` gave: the flags, or why there are none. */
struct FlagsReply
{
  bool ok = false;
  QString error;        ///< what went wrong (when !ok), naming the command
  QStringList warnings;  ///< parts of the description this panel only half understands
  FlagSet flags;
};

/**
 * @brief Asks `calibrate --describe-flags` (a child process, never on the GUI thread) for the
 * flags the Calibration tab offers. The environment variable ATOM_CALIBRATE overrides the
 * program (tests).
 */
class FlagsClient : public QObject
{
  Q_OBJECT
public:
  using Done = std::function<void(const FlagsReply& reply)>;

  explicit FlagsClient(QObject* parent = nullptr);

  /** @brief The process runner (tests point it at a fake). */
  JsonToolClient* tool() { return &tool_; }

  /** @brief Fetch the flags; @p done runs once on the GUI thread. False if a fetch is running. */
  bool fetch(Done done, int timeout_ms = 30000);

private:
  JsonToolClient tool_;
};

}  // namespace atom_rviz_calibration
