#pragma once

#include <QJsonObject>
#include <QJsonValue>
#include <QMap>
#include <QString>
#include <QStringList>
#include <QVector>

namespace atom_rviz_calibration
{
/** @brief dest of the flag the panel always passes itself (calibrate writes its results there). */
constexpr const char* kResultsFileDest = "results_file";
/** @brief dest of the input dataset flag (pre-filled from the Collect Data tab). */
constexpr const char* kDatasetDest = "json_file";
/** @brief dest of the ground-truth flag (-gt; pre-filled when the dataset has one beside it). */
constexpr const char* kGroundTruthDest = "ground_truth";
/** @brief dest of the calibrated-description flag (-ox; on by default, written only on a good verdict). */
constexpr const char* kOutputXacroDest = "output_xacro";

/** @brief One value a calibrate flag takes, as `calibrate --describe-flags` describes it. */
struct FlagValue
{
  QString metavar;  ///< e.g. "FRACTION"
  QString type;     ///< int | float | choice | path | selection | string
  QString unit;     ///< "px", "m", "rad", "s", … or empty
  bool has_min = false;
  bool has_max = false;
  double min = 0.0;
  double max = 0.0;
  bool min_exclusive = false;
  bool max_exclusive = false;
  QStringList choices;   ///< for "choice"
  QJsonValue suggested;  ///< value to pre-fill when the flag is turned on (null when none)
  QString path_mode;     ///< "open" | "save" for "path"
  QString file_filter;   ///< Qt file-dialog filter for "path" (may be empty)
  QString selects;       ///< "sensors" | "collections" for "selection"
};

/** @brief One flag of calibrate. */
struct Flag
{
  QString name;       ///< as typed, e.g. "-sr"
  QString long_name;  ///< e.g. "--sample_residuals"
  QString dest;       ///< argparse dest: the stable key (.rviz settings use it)
  QString group;      ///< a FlagGroup id
  QString help;
  bool required = false;
  QString type;              ///< "bool" or the first value's type
  QJsonValue default_value;  ///< scalar, list (several values) or null (not used when absent)
  QVector<FlagValue> values;  ///< empty for a bool flag

  bool isBool() const { return values.isEmpty(); }
  /** @brief Text to pre-fill value @p i with: its suggested value, else the default, else "". */
  QString initialText(int i) const;
  /** @brief The value syntax for help, e.g. "T R" (metavars joined), "" for a bool flag. */
  QString syntax() const;
  /** @brief "default 1.0, in (0, ∞)" style description of the value(s), for help and tooltips. */
  QString valueSummary() const;
};

/** @brief A display group of flags. */
struct FlagGroup
{
  QString id;
  QString title;
};

/** @brief Every flag calibrate takes, in display order. */
struct FlagSet
{
  QString program;
  int format = 0;
  QVector<FlagGroup> groups;
  QVector<Flag> flags;  ///< grouped: the groups' order, then the order calibrate lists them in

  const Flag* find(const QString& dest) const;
  /** @brief Title of group @p id (the id itself when the group is not listed). */
  QString groupTitle(const QString& id) const;
};

/** @brief The state of one flag in the panel: on/off and its values as typed. */
struct FlagState
{
  bool on = false;
  QStringList values;
};
using FlagStates = QMap<QString, FlagState>;  ///< by dest

/**
 * @brief Read `calibrate --describe-flags` output.
 *
 * @param[out] out the flags, sorted into display order (groups' order, then listing order;
 *             a flag of an unlisted group goes last)
 * @param[out] error why the JSON cannot be used (names the flag and key at fault)
 * @param[out] warnings things this panel only half understands (an unknown value type is
 *             edited as plain text); the flags are still usable
 * @return false when @p json is not a usable description (format, missing keys, no flags)
 */
bool parseFlagSet(const QJsonObject& json, FlagSet* out, QString* error, QStringList* warnings);

/**
 * @brief The calibrate argument list (after the program) for @p states.
 *
 * In display order: a required flag whenever all its values are filled in; another flag when it
 * is on and (for a valued flag) all its values are filled in; the results-file flag is never
 * taken from @p states: it is appended with @p results_file when that is not empty.
 */
QStringList buildCalibrateArguments(const FlagSet& flags, const FlagStates& states, const QString& results_file);

/** @brief Names of the required flags (e.g. "-json") whose values are not all filled in. */
QStringList missingRequiredFlags(const FlagSet& flags, const FlagStates& states);

}  // namespace atom_rviz_calibration
