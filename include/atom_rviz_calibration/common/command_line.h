#pragma once

#include <QSet>
#include <QString>
#include <QStringList>

namespace atom_rviz_calibration
{
/** @brief Quote one argument for display: as is if it is a plain word, else shell-safe quoted. */
QString quoteForDisplay(const QString& arg, bool force_quotes = false);

/**
 * @brief A copy-pasteable shell line for `program args...` (for display only: the panel never
 * runs a shell).
 *
 * Arguments that are not plain words are single-quoted; the values that follow a flag in
 * @p quoted_flags (selections such as "0-9" or "a,b") are always double-quoted.
 */
QString commandLineForDisplay(const QString& program, const QStringList& args, const QSet<QString>& quoted_flags = {});

}  // namespace atom_rviz_calibration
