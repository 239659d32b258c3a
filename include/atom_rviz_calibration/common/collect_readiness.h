#pragma once

// collect_data's readiness message (/collect_data/readiness), under the name the panel uses.
#include <atom_rviz_calibration/CollectReadiness.h>

namespace atom_rviz_calibration
{
using ReadinessMsg = CollectReadiness;
using ReadinessMsgConstPtr = CollectReadinessConstPtr;
}  // namespace atom_rviz_calibration
