#pragma once

#include <string>

#include "atom_rviz_calibration/common/backend_link.h"

namespace atom_rviz_calibration
{
/**
 * @brief The Initial Estimate tab's calls to set_initial_estimate (the compute* halves of its
 * onXClicked / computeX pairs, run on a BackendLink worker).
 * Each returns ok = the node's success, message = its message.
 */
namespace initial_estimate_calls
{
/** @brief GetSensorInteractiveMarker: payload = QVariantList{visible (bool), scale (double)}. */
CallResult computeGetMarker(ServiceClients& clients, const std::string& service);
/** @brief SetSensorInteractiveMarker with @p visible and @p scale (marker size). */
CallResult computeSetMarker(ServiceClients& clients, const std::string& service, bool visible, float scale);
/** @brief A std_srvs/Trigger service (save_poses, reset_all_poses, <sensor>/reset_pose). */
CallResult computeTrigger(ServiceClients& clients, const std::string& service);
/** @brief "/set_initial_estimate/<sensor>/<what>". */
std::string sensorService(const QString& sensor, const char* what);
}  // namespace initial_estimate_calls

}  // namespace atom_rviz_calibration
