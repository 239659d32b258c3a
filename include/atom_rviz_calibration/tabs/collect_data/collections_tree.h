#pragma once

#include <QHash>
#include <QMap>
#include <QObject>
#include <QSet>
#include <QString>
#include <QStringList>
#include <QVector>

#include "atom_rviz_calibration/common/dataset_summary.h"

class QElapsedTimer;
class QTreeWidget;
class QTreeWidgetItem;

namespace atom_rviz_calibration
{
/**
 * @brief The Collect Data tree, kept up to date incrementally: one item per collection (its check
 * box includes / excludes it from calibration; detected/sensors, marked when partial, incomplete —
 * calibrate drops it — or an outlier of the last calibration), one child per sensor label.
 *
 * Collections given are taken in and their items made in slices of at most kSliceMs on the GUI
 * thread (a full dataset of thousands of
 * collections never stalls it); changed collections are updated in place, new ones inserted in
 * name order, removed ones taken out. Expanded collections stay expanded, the newest is opened when
 * the tree first fills or grows, the selected collection stays selected while it exists.
 */
class CollectionsTree : public QObject
{
  Q_OBJECT
public:
  /** Longest slice of item making per event-loop turn (ms). */
  static constexpr int kSliceMs = 12;
  /** At most this many items made per slice (adding them to the view costs time after the slice). */
  static constexpr int kMaxPerSlice = 250;

  explicit CollectionsTree(QTreeWidget* tree, QObject* parent = nullptr);

  /** @brief Replace every collection with @p collections (sorted by name). */
  void setAll(const QVector<CollectionSummary>& collections);
  /** @brief Update or add @p collections; remove @p removed (names). */
  void apply(const QVector<CollectionSummary>& collections, const QStringList& removed);
  /** @brief Label children name the pattern too ("sensor · pattern"). */
  void setManyPatterns(bool many) { many_patterns_ = many; }
  /** @brief Outliers of the last calibration: collection -> why (shown on its row); {} clears. */
  void setOutliers(const QMap<QString, QString>& outliers);
  /** @brief Collections left out of calibration (their check box cleared); no signal. */
  void setExcluded(const QStringList& excluded);

  /** @brief The excluded collections, in name order. */
  QStringList excluded() const;
  /** @brief Every collection's name, in order (those taken in: see settled()). */
  const QStringList& names() const { return order_; }
  int count() const { return order_.size(); }
  /** @brief Collections still to be taken in or made (0 once the tree shows every collection). */
  int pending() const { return pending_.size() + inbox_.size(); }
  /** @brief The collection selected in the tree ("" when none). */
  QString selected() const;
  /** @brief Select @p name's row (when it exists; else when it is made), without a selection signal. */
  void select(const QString& name);
  const CollectionSummary* collection(const QString& name) const;

Q_SIGNALS:
  /** @brief The user ticked or cleared a collection's check box: the excluded collections now. */
  void excludedChanged(const QStringList& excluded);
  /** @brief Every collection given has been taken in and its item made. */
  void settled();

private:
  void schedule();
  void takeIn(const QElapsedTimer& clock);
  void queue(const QString& name);
  void renderSlice();
  void render(QTreeWidgetItem* top, const CollectionSummary& c);
  int insertionIndex(const QString& name) const;
  void onItemChanged(QTreeWidgetItem* item, int column);

  QTreeWidget* tree_;
  QVector<CollectionSummary> inbox_;        // given, not taken in yet
  QHash<QString, CollectionSummary> data_;
  QStringList order_;                       // every collection, in name order
  QHash<QString, QTreeWidgetItem*> items_;  // made items
  QStringList pending_;                     // still to make / update, in name order
  QSet<QString> pending_set_;
  QSet<QString> excluded_;
  QSet<QString> expanded_;
  QMap<QString, QString> outliers_;
  QString keep_;  // to select once made
  bool many_patterns_ = false;
  bool scheduled_ = false;
  bool open_newest_ = false;
  bool filling_ = false;  // the first fill of an empty tree (its newest is opened once, at the end)
};

/** @brief A collection's Detected column: "4/4 ✓", "4/4 ◐ partial", "3/4 ⚠ dropped", "0/4 ✗ dropped". */
QString collectionMark(const CollectionSummary& c);
/** @brief A label's Detected column: "✓ yes", "◐ partial" (a camera saw part of the pattern), "✗ no" or "– no data". */
QString labelMark(const SensorLabelSummary& l);

}  // namespace atom_rviz_calibration
