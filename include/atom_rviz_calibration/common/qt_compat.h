#pragma once

#include <QString>
#include <QtGlobal>

namespace atom_rviz_calibration
{
/** @brief QString::split's "skip empty parts" on Qt 5.12 (Ubuntu 20.04) and on newer Qt. */
#if QT_VERSION >= QT_VERSION_CHECK(5, 14, 0)
constexpr Qt::SplitBehavior kSkipEmptyParts = Qt::SkipEmptyParts;
#else
constexpr QString::SplitBehavior kSkipEmptyParts = QString::SkipEmptyParts;
#endif

}  // namespace atom_rviz_calibration
