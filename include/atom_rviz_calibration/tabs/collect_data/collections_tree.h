#pragma once

#include <QString>

#include "atom_rviz_calibration/common/dataset_summary.h"

class QTreeWidget;

namespace atom_rviz_calibration
{
/**
 * @brief Show @p dataset in @p tree: one item per collection (sensors that detected the pattern
 * / sensors, marked when calibrate drops it or a camera saw only part of the pattern), one child
 * per sensor label (detected / partial, number of points).
 *
 * Expanded collections stay expanded; the newest one is opened when the tree first fills or
 * grew (a save: what was just labelled). The collection named @p keep is selected again when it
 * still exists.
 * @return the selected collection's name, or "" when @p keep is gone
 */
QString fillCollectionsTree(QTreeWidget* tree, const DatasetSummary& dataset, const QString& keep);

/** @brief A collection's Detected column: "4/4 ✓", "4/4 ◐ partial", "3/4 ⚠ dropped", "0/4 ✗ dropped". */
QString collectionMark(const CollectionSummary& c);
/** @brief A label's Detected column: "✓ yes", "◐ partial" (a camera saw part of the pattern) or "✗ no". */
QString labelMark(const SensorLabelSummary& l);

}  // namespace atom_rviz_calibration
