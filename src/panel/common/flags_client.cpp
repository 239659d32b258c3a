#include "atom_rviz_calibration/common/flags_client.h"

namespace atom_rviz_calibration
{
FlagsClient::FlagsClient(QObject* parent)
  : QObject(parent), tool_(QStringLiteral("calibrate"), "ATOM_CALIBRATE", this)
{
}

bool FlagsClient::fetch(Done done, int timeout_ms)
{
  const QString command = tool_.commandDescription() + QStringLiteral(" --describe-flags");
  return tool_.start({ QStringLiteral("--describe-flags") }, {},
                     [done, command](const QJsonObject& json) {
                       FlagsReply reply;
                       QString error;
                       reply.ok = parseFlagSet(json, &reply.flags, &error, &reply.warnings);
                       if (!reply.ok && json.value("ok").isBool() && !json.value("ok").toBool())
                         reply.error = error;  // the runner's message names the program and what failed
                       else if (!reply.ok)
                         reply.error = QStringLiteral("%1 printed an unusable flag description: %2").arg(command, error);
                       done(reply);
                     },
                     timeout_ms);
}

}  // namespace atom_rviz_calibration
