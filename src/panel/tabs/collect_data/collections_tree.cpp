#include "atom_rviz_calibration/tabs/collect_data/collections_tree.h"

#include <QColor>
#include <QSet>
#include <QSignalBlocker>
#include <QTreeWidget>

namespace atom_rviz_calibration
{
namespace
{
const QColor kBad(0xc6, 0x28, 0x28);
const QColor kGood(0x2e, 0x7d, 0x32);
const QColor kWarn(0xe6, 0x8a, 0x00);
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
  if (!l.detected || l.num_points == 0)
    return QStringLiteral("✗ no");
  if (l.partial)
    return QStringLiteral("◐ partial");
  return QStringLiteral("✓ yes");
}

QString fillCollectionsTree(QTreeWidget* tree, const DatasetSummary& dataset, const QString& keep)
{
  QSet<QString> expanded;
  for (int i = 0; i < tree->topLevelItemCount(); ++i)
    if (tree->topLevelItem(i)->isExpanded())
      expanded.insert(tree->topLevelItem(i)->data(0, Qt::UserRole).toString());
  const bool first_fill = tree->topLevelItemCount() == 0;
  const int had = tree->topLevelItemCount();
  const bool many_patterns = dataset.patterns.size() > 1;

  const QSignalBlocker block(tree);
  tree->setUpdatesEnabled(false);
  tree->clear();
  QTreeWidgetItem* to_select = nullptr;
  for (const CollectionSummary& c : dataset.collections)
  {
    auto* top = new QTreeWidgetItem(tree);
    top->setText(0, QStringLiteral("collection %1").arg(c.name));
    top->setText(1, collectionMark(c));
    top->setData(0, Qt::UserRole, c.name);
    top->setData(1, Qt::UserRole, c.dropped() ? "dropped" : c.anyPartial() ? "partial" : "complete");
    QString tip = QStringLiteral("%1 of %2 sensors detected the pattern").arg(c.detected_count).arg(c.sensor_count);
    if (c.dropped())
    {
      tip += QStringLiteral(".\ncalibrate leaves this collection out (not detected by %1); -uic keeps it.")
                 .arg(c.missing.join(", "));
      top->setForeground(1, kBad);
    }
    else if (c.anyPartial())
    {
      tip += QStringLiteral(".\nA camera saw only part of the pattern (used; -rpd leaves such detections out).");
      top->setForeground(1, kWarn);
    }
    else
      top->setForeground(1, kGood);
    top->setToolTip(0, tip);
    top->setToolTip(1, tip);
    for (const SensorLabelSummary& l : c.labels)
    {
      auto* child = new QTreeWidgetItem(top);
      child->setText(0, many_patterns ? QStringLiteral("%1 · %2").arg(l.sensor, l.pattern) : l.sensor);
      child->setText(1, labelMark(l));
      const bool seen = l.detected && l.num_points > 0;
      child->setForeground(1, !seen ? kBad : l.partial ? kWarn : kGood);
      child->setText(2, l.expected_points > 0 && seen ? QStringLiteral("%1/%2").arg(l.num_points).arg(l.expected_points)
                                                      : QString::number(l.num_points));
      child->setTextAlignment(2, Qt::AlignRight | Qt::AlignVCenter);
      child->setData(0, Qt::UserRole, c.name);
      if (l.partial)
        child->setToolTip(1, QStringLiteral("%1 of the pattern's %2 corners detected").arg(l.num_points).arg(l.expected_points));
    }
    top->setExpanded(expanded.contains(c.name));
    if (c.name == keep)
      to_select = top;
  }
  if ((first_fill || tree->topLevelItemCount() > had) && tree->topLevelItemCount() > 0)
    tree->topLevelItem(tree->topLevelItemCount() - 1)->setExpanded(true);
  tree->setUpdatesEnabled(true);
  if (!to_select)
    return {};
  to_select->setSelected(true);
  return keep;
}

}  // namespace atom_rviz_calibration
