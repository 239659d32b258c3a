#pragma once

#include <QByteArray>
#include <QMap>
#include <QString>
#include <QStringList>

namespace atom_rviz_calibration
{
/**
 * @brief The collections a calibration's results (calibrate's -rf JSON) single out, with why:
 * every `outliers` and `rejected` entry ("hand_camera 152σ") and every `dropped_collections`
 * entry that is not merely incomplete (those the tree marks already). {} when @p results_json is
 * not a results object.
 */
QMap<QString, QString> outlierCollections(const QByteArray& results_json);

/** @brief calibrate's -csf leaving out @p excluded collections: "!7,!12", runs as ranges ("!3-9"); "" when none. */
QString exclusionSelection(const QStringList& excluded);

}  // namespace atom_rviz_calibration
