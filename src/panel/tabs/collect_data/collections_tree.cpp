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
}  // namespace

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
    int detected = 0;
    for (const SensorLabelSummary& l : c.labels)
      detected += l.detected ? 1 : 0;
    auto* top = new QTreeWidgetItem(tree);
    top->setText(0, QStringLiteral("collection %1").arg(c.name));
    top->setText(1, QStringLiteral("%1/%2").arg(detected).arg(c.labels.size()));
    top->setData(0, Qt::UserRole, c.name);
    top->setToolTip(1, "sensors that detected the pattern / sensors");
    for (const SensorLabelSummary& l : c.labels)
    {
      auto* child = new QTreeWidgetItem(top);
      child->setText(0, many_patterns ? QStringLiteral("%1 · %2").arg(l.sensor, l.pattern) : l.sensor);
      child->setText(1, l.detected ? QStringLiteral("✓ yes") : QStringLiteral("✗ no"));
      child->setForeground(1, l.detected ? kGood : kBad);
      child->setText(2, QString::number(l.num_points));
      child->setTextAlignment(2, Qt::AlignRight | Qt::AlignVCenter);
      child->setData(0, Qt::UserRole, c.name);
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
