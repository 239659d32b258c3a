#include "atom_rviz_calibration/tabs/collect_data/collections_tree.h"

#include <QColor>
#include <QElapsedTimer>
#include <QSignalBlocker>
#include <QTimer>
#include <QTreeWidget>

#include <algorithm>

namespace atom_rviz_calibration
{
namespace
{
const QColor kBad(0xc6, 0x28, 0x28);
const QColor kGood(0x2e, 0x7d, 0x32);
const QColor kWarn(0xe6, 0x8a, 0x00);
const QColor kGrey(0x75, 0x75, 0x75);

bool sameLabel(const SensorLabelSummary& a, const SensorLabelSummary& b)
{
  return a.sensor == b.sensor && a.pattern == b.pattern && a.detected == b.detected && a.num_points == b.num_points &&
         a.partial == b.partial && a.expected_points == b.expected_points && a.counted == b.counted &&
         a.no_data == b.no_data;
}

bool sameRow(const CollectionSummary& a, const CollectionSummary& b)
{
  if (a.detected_count != b.detected_count || a.sensor_count != b.sensor_count || a.missing != b.missing ||
      a.labels.size() != b.labels.size())
    return false;
  for (int i = 0; i < a.labels.size(); ++i)
    if (!sameLabel(a.labels[i], b.labels[i]))
      return false;
  return true;
}
}  // namespace

QString collectionMark(const CollectionSummary& c)
{
  QString text = QStringLiteral("%1/%2").arg(c.detected_count).arg(c.sensor_count);
  if (c.detected_count == 0)
    return text + QStringLiteral(" ✗ dropped");
  if (c.dropped())
    return text + QStringLiteral(" ⚠ dropped");
  if (c.anyPartial())
    return text + QStringLiteral(" ◐ partial");
  return text + QStringLiteral(" ✓");
}

QString labelMark(const SensorLabelSummary& l)
{
  if (l.no_data)
    return QStringLiteral("– no data");
  if (!l.seen())
    return QStringLiteral("✗ no");
  if (l.partial)
    return QStringLiteral("◐ partial");
  return QStringLiteral("✓ yes");
}

CollectionsTree::CollectionsTree(QTreeWidget* tree, QObject* parent) : QObject(parent), tree_(tree)
{
  connect(tree_, &QTreeWidget::itemChanged, this, &CollectionsTree::onItemChanged);
  connect(tree_, &QTreeWidget::itemExpanded, this,
          [this](QTreeWidgetItem* i) { expanded_.insert(i->data(0, Qt::UserRole).toString()); });
  connect(tree_, &QTreeWidget::itemCollapsed, this,
          [this](QTreeWidgetItem* i) { expanded_.remove(i->data(0, Qt::UserRole).toString()); });
}

void CollectionsTree::setAll(const QVector<CollectionSummary>& collections)
{
  inbox_.clear();  // superseded
  QSet<QString> keep;
  keep.reserve(collections.size());
  for (const CollectionSummary& c : collections)
    keep.insert(c.name);
  QStringList gone;
  for (const QString& name : order_)
    if (!keep.contains(name))
      gone << name;
  apply(collections, gone);
}

void CollectionsTree::apply(const QVector<CollectionSummary>& collections, const QStringList& removed)
{
  if (!removed.isEmpty())
  {
    const QSignalBlocker block(tree_);
    QSet<QString> gone;
    for (const QString& name : removed)
    {
      gone.insert(name);
      data_.remove(name);
      pending_set_.remove(name);
      if (QTreeWidgetItem* item = items_.take(name))
        delete item;  // takes it out of the tree
    }
    auto out = [&gone](const QString& n) { return gone.contains(n); };
    order_.erase(std::remove_if(order_.begin(), order_.end(), out), order_.end());
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(), out), pending_.end());
    for (int i = inbox_.size() - 1; i >= 0; --i)
      if (gone.contains(inbox_[i].name))
        inbox_.remove(i);
  }
  inbox_ += collections;  // taken in (and made) in slices: a full dataset never stalls the GUI thread
  schedule();
}

void CollectionsTree::schedule()
{
  if (scheduled_)
    return;
  scheduled_ = true;
  QTimer::singleShot(0, this, &CollectionsTree::renderSlice);
}

void CollectionsTree::takeIn(const QElapsedTimer& clock)
{
  int done = 0;
  while (done < inbox_.size() && (done % 50 != 0 || clock.elapsed() < kSliceMs))
  {
    const CollectionSummary& c = inbox_[done++];
    auto it = data_.find(c.name);
    if (it != data_.end())
    {
      if (sameRow(*it, c))
        continue;
      *it = c;
    }
    else
    {
      const bool first = order_.isEmpty();
      const bool newest = first || collectionBefore(order_.last(), c.name);
      data_.insert(c.name, c);
      if (newest)
        order_ << c.name;
      else
        order_.insert(std::lower_bound(order_.begin(), order_.end(), c.name, collectionBefore), c.name);
      open_newest_ = open_newest_ || first || (newest && !filling_);
    }
    queue(c.name);
  }
  inbox_.remove(0, done);
}

void CollectionsTree::queue(const QString& name)
{
  if (pending_set_.contains(name))
    return;
  pending_set_.insert(name);
  if (pending_.isEmpty() || collectionBefore(pending_.last(), name))
    pending_ << name;
  else
    pending_.insert(std::lower_bound(pending_.begin(), pending_.end(), name, collectionBefore), name);
}

int CollectionsTree::insertionIndex(const QString& name) const
{
  int lo = 0, hi = tree_->topLevelItemCount();
  while (lo < hi)
  {
    const int mid = (lo + hi) / 2;
    if (collectionBefore(tree_->topLevelItem(mid)->data(0, Qt::UserRole).toString(), name))
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

void CollectionsTree::renderSlice()
{
  scheduled_ = false;
  QElapsedTimer clock;
  clock.start();
  filling_ = filling_ || order_.isEmpty();
  takeIn(clock);
  const QSignalBlocker block(tree_);
  QList<QTreeWidgetItem*> at_end;  // new items after every made one: added in one go
  int done = 0;
  while (done < pending_.size() && done < kMaxPerSlice && (done % 10 != 0 || clock.elapsed() < kSliceMs))
  {
    const QString name = pending_[done++];
    pending_set_.remove(name);
    const CollectionSummary& c = data_[name];
    QTreeWidgetItem* item = items_.value(name);
    if (!item)
    {
      item = new QTreeWidgetItem;
      item->setData(0, Qt::UserRole, name);
      item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
      item->setCheckState(0, excluded_.contains(name) ? Qt::Unchecked : Qt::Checked);
      items_.insert(name, item);
      render(item, c);
      const int index = at_end.isEmpty() ? insertionIndex(name) : tree_->topLevelItemCount();
      if (!at_end.isEmpty() || index == tree_->topLevelItemCount())
        at_end << item;
      else
        tree_->insertTopLevelItem(index, item);
    }
    else
      render(item, c);
  }
  pending_.erase(pending_.begin(), pending_.begin() + done);
  tree_->addTopLevelItems(at_end);
  for (QTreeWidgetItem* item : at_end)
    if (expanded_.contains(item->data(0, Qt::UserRole).toString()))
      item->setExpanded(true);
  if (!keep_.isEmpty() && items_.contains(keep_))
  {
    items_.value(keep_)->setSelected(true);
    keep_.clear();
  }
  if (!pending_.isEmpty() || !inbox_.isEmpty())
  {
    schedule();
    return;
  }
  filling_ = false;
  if (open_newest_ && tree_->topLevelItemCount() > 0)
  {
    QTreeWidgetItem* newest = tree_->topLevelItem(tree_->topLevelItemCount() - 1);
    newest->setExpanded(true);
    expanded_.insert(newest->data(0, Qt::UserRole).toString());
  }
  open_newest_ = false;
  Q_EMIT settled();
}

void CollectionsTree::render(QTreeWidgetItem* top, const CollectionSummary& c)
{
  const QString outlier = outliers_.value(c.name);
  top->setText(0, QStringLiteral("collection %1").arg(c.name));
  top->setText(1, collectionMark(c) + (outlier.isEmpty() ? QString() : QStringLiteral(" ⊘ outlier")));
  top->setData(1, Qt::UserRole, c.dropped() ? "dropped" : !outlier.isEmpty() ? "outlier" : c.anyPartial() ? "partial" : "complete");
  QString tip = QStringLiteral("%1 of %2 sensors detected the pattern").arg(c.detected_count).arg(c.sensor_count);
  QColor colour = kGood;
  if (c.dropped())
  {
    tip += QStringLiteral(".\ncalibrate leaves this collection out (not detected by %1); -uic keeps it.")
               .arg(c.missing.join(", "));
    colour = kBad;
  }
  else if (c.anyPartial())
  {
    tip += QStringLiteral(".\nA camera saw only part of the pattern (used; -rpd leaves such detections out).");
    colour = kWarn;
  }
  if (!outlier.isEmpty())
  {
    tip += QStringLiteral("\nThe last calibration found an outlier here: %1").arg(outlier);
    colour = kBad;
  }
  tip += QStringLiteral("\nUntick to leave it out of the calibration (-csf).");
  top->setForeground(1, colour);
  top->setToolTip(0, tip);
  top->setToolTip(1, tip);

  qDeleteAll(top->takeChildren());
  for (const SensorLabelSummary& l : c.labels)
  {
    auto* child = new QTreeWidgetItem(top);
    child->setText(0, many_patterns_ && !l.pattern.isEmpty() ? QStringLiteral("%1 · %2").arg(l.sensor, l.pattern) : l.sensor);
    child->setText(1, labelMark(l));
    child->setForeground(1, l.no_data ? kGrey : !l.seen() ? kBad : l.partial ? kWarn : kGood);
    if (l.counted)
      child->setText(2, l.expected_points > 0 && l.seen() ? QStringLiteral("%1/%2").arg(l.num_points).arg(l.expected_points)
                                                          : QString::number(l.num_points));
    child->setTextAlignment(2, Qt::AlignRight | Qt::AlignVCenter);
    child->setData(0, Qt::UserRole, c.name);
    if (l.partial)
      child->setToolTip(1, l.counted ? QStringLiteral("%1 of the pattern's %2 corners detected").arg(l.num_points).arg(l.expected_points)
                                     : QStringLiteral("only part of the pattern's corners detected"));
  }
}

void CollectionsTree::setOutliers(const QMap<QString, QString>& outliers)
{
  QSet<QString> touched;
  for (auto it = outliers_.begin(); it != outliers_.end(); ++it)
    touched.insert(it.key());
  for (auto it = outliers.begin(); it != outliers.end(); ++it)
    touched.insert(it.key());
  outliers_ = outliers;
  const QSignalBlocker block(tree_);
  for (const QString& name : touched)
    if (QTreeWidgetItem* item = items_.value(name))
      render(item, data_[name]);
}

void CollectionsTree::setExcluded(const QStringList& excluded)
{
  excluded_.clear();
  for (const QString& name : excluded)
    excluded_.insert(name);
  const QSignalBlocker block(tree_);
  for (auto it = items_.begin(); it != items_.end(); ++it)
    it.value()->setCheckState(0, excluded_.contains(it.key()) ? Qt::Unchecked : Qt::Checked);
}

QStringList CollectionsTree::excluded() const
{
  QStringList out;
  for (const QString& name : excluded_)
    out << name;
  std::sort(out.begin(), out.end(), collectionBefore);
  return out;
}

void CollectionsTree::onItemChanged(QTreeWidgetItem* item, int column)
{
  if (column != 0 || item->parent())
    return;
  const QString name = item->data(0, Qt::UserRole).toString();
  const bool out = item->checkState(0) == Qt::Unchecked;
  if (out == excluded_.contains(name))
    return;
  if (out)
    excluded_.insert(name);
  else
    excluded_.remove(name);
  Q_EMIT excludedChanged(excluded());
}

QString CollectionsTree::selected() const
{
  const auto items = tree_->selectedItems();
  return items.isEmpty() ? QString() : items.first()->data(0, Qt::UserRole).toString();
}

void CollectionsTree::select(const QString& name)
{
  const QSignalBlocker block(tree_);
  if (QTreeWidgetItem* item = items_.value(name))
  {
    item->setSelected(true);
    keep_.clear();
  }
  else
    keep_ = name;
}

const CollectionSummary* CollectionsTree::collection(const QString& name) const
{
  auto it = data_.constFind(name);
  return it == data_.constEnd() ? nullptr : &*it;
}

}  // namespace atom_rviz_calibration
