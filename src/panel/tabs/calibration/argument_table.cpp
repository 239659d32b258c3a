#include "atom_rviz_calibration/tabs/calibration/argument_table.h"

#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QJsonArray>
#include <QSignalBlocker>
#include <QTableWidget>

#include "atom_rviz_calibration/tabs/calibration/flag_editors.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr int kRowHeight = 24;
constexpr int kGroupRowHeight = 19;
constexpr int kMaxLabelWidth = 232;  // longer labels are elided (the tooltip has them in full)

QWidget* editorsCell(const QVector<ValueEditor*>& editors)
{
  auto* w = new QWidget;
  auto* lay = new QHBoxLayout(w);
  lay->setContentsMargins(2, 0, 2, 0);
  lay->setSpacing(4);
  bool stretched = false;
  for (ValueEditor* e : editors)
  {
    const QString type = e->desc().type;
    const bool wide = type == "path" || type == "string" || type == "selection";
    lay->addWidget(e->widget(), wide ? 1 : 0);
    stretched = stretched || wide;
  }
  if (!stretched)
    lay->addStretch(1);
  return w;
}
}  // namespace

ArgumentTable::ArgumentTable(QTableWidget* table, QObject* parent) : QObject(parent), table_(table)
{
  table_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Interactive);
  table_->setTextElideMode(Qt::ElideRight);
  table_->setWordWrap(false);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->verticalHeader()->setDefaultSectionSize(kRowHeight);
  connect(table_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
    if (!loading_ && item->column() == 0 && !item->data(Qt::UserRole).toString().isEmpty())
    {
      touched_.insert(item->data(Qt::UserRole).toString());  // ticked or unticked by the user
      Q_EMIT changed();
      Q_EMIT edited();
    }
  });
}

void ArgumentTable::showPlaceholder(const QString& text)
{
  const QSignalBlocker block(table_);
  table_->clearSpans();
  table_->setRowCount(0);
  rows_.clear();
  ready_ = false;
  table_->insertRow(0);
  auto* item = new QTableWidgetItem(text);
  item->setFlags(Qt::ItemIsEnabled);
  item->setToolTip(text);
  table_->setItem(0, 0, item);
  table_->setSpan(0, 0, 1, 2);
}

void ArgumentTable::setFlags(const FlagSet& flags)
{
  loading_ = true;
  {
    const QSignalBlocker block(table_);
    table_->clearSpans();
    table_->setRowCount(0);
    rows_.clear();
    flags_ = flags;
    QString group;
    for (const Flag& f : flags_.flags)
    {
      if (f.dest == kResultsFileDest)
        continue;  // the tab passes its own results file
      if (rows_.isEmpty() || f.group != group)
      {
        group = f.group;
        addGroupRow(flags_.groupTitle(group));
      }
      addFlagRow(f);
    }
  }
  table_->resizeColumnToContents(0);
  table_->setColumnWidth(0, std::min(table_->columnWidth(0), kMaxLabelWidth));
  ready_ = true;
  const FlagStates pending = pending_;
  pending_.clear();
  for (auto it = pending.begin(); it != pending.end(); ++it)
    applyState(it.key(), it.value());  // a dest calibrate no longer has is dropped
  setSensors(sensors_);
  applyDataset();
  loading_ = false;
}

void ArgumentTable::addGroupRow(const QString& title)
{
  const int r = table_->rowCount();
  table_->insertRow(r);
  auto* item = new QTableWidgetItem(title);
  item->setFlags(Qt::ItemIsEnabled);
  QFont bold = item->font();
  bold.setBold(true);
  item->setFont(bold);
  item->setBackground(table_->palette().color(QPalette::Button));
  table_->setItem(r, 0, item);
  table_->setSpan(r, 0, 1, 2);
  table_->setRowHeight(r, kGroupRowHeight);
}

void ArgumentTable::addFlagRow(const Flag& f)
{
  Row row;
  row.row = table_->rowCount();
  table_->insertRow(row.row);
  row.item = new QTableWidgetItem(QStringLiteral("%1  %2").arg(f.name, flagLabel(f)));
  row.item->setData(Qt::UserRole, f.dest);
  const QString summary = f.valueSummary();
  const QString tip = QStringLiteral("%1 (%2)\n%3%4")
                          .arg(f.name, f.long_name, f.help, summary.isEmpty() ? QString() : "\n" + summary);
  row.item->setToolTip(tip);
  if (f.required)
    row.item->setFlags(Qt::ItemIsEnabled);
  else
  {
    row.item->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
    row.item->setCheckState(Qt::Unchecked);
  }
  table_->setItem(row.row, 0, row.item);
  if (f.isBool())
  {
    auto* desc = new QTableWidgetItem(f.help);
    desc->setFlags(Qt::ItemIsEnabled);
    desc->setForeground(table_->palette().color(QPalette::Disabled, QPalette::Text));
    desc->setToolTip(tip);
    table_->setItem(row.row, 1, desc);
  }
  else
  {
    for (int i = 0; i < f.values.size(); ++i)
    {
      const QString name = f.values.size() == 1 ? "arg_" + f.dest : QStringLiteral("arg_%1_%2").arg(f.dest).arg(i);
      const QJsonValue d = f.default_value.isArray() ? f.default_value.toArray().at(i) : f.default_value;
      ValueEditor* e = ValueEditor::create(f.values[i], d, name);
      e->setText(f.initialText(i));
      e->widget()->setToolTip(tip);
      const QString dest = f.dest;
      connect(e, &ValueEditor::edited, this, [this, dest]() { onEdited(dest); });
      connect(e, &ValueEditor::changed, this, [this]() {
        if (!loading_)
          Q_EMIT changed();
      });
      row.editors << e;
    }
    table_->setCellWidget(row.row, 1, editorsCell(row.editors));
  }
  rows_.insert(f.dest, row);
}

void ArgumentTable::onEdited(const QString& dest)
{
  if (loading_)
    return;
  const Row& row = rows_[dest];
  touched_.insert(dest);
  // Editing a value ticks its flag: nobody types a seed they do not want used.
  if (row.item->flags() & Qt::ItemIsUserCheckable)
  {
    const QSignalBlocker block(table_);
    row.item->setCheckState(Qt::Checked);
  }
  Q_EMIT changed();
  Q_EMIT edited();
}

FlagStates ArgumentTable::states() const
{
  if (!ready_)
    return pending_;
  FlagStates out;
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
  {
    FlagState s;
    s.on = !(it->item->flags() & Qt::ItemIsUserCheckable) || it->item->checkState() == Qt::Checked;
    for (const ValueEditor* e : it->editors)
      s.values << e->text();
    out.insert(it.key(), s);
  }
  return out;
}

void ArgumentTable::applyState(const QString& dest, const FlagState& state)
{
  if (!rows_.contains(dest))
    return;
  const Row& row = rows_[dest];
  for (int i = 0; i < row.editors.size() && i < state.values.size(); ++i)
    row.editors[i]->setText(state.values[i]);
  if (row.item->flags() & Qt::ItemIsUserCheckable)
  {
    const QSignalBlocker block(table_);
    row.item->setCheckState(state.on ? Qt::Checked : Qt::Unchecked);
  }
}

void ArgumentTable::setState(const QString& dest, bool on, const QStringList& values)
{
  touched_.insert(dest);
  FlagState s{ on, values };
  if (!ready_)
  {
    if (values.isEmpty())
      s.values = pending_.value(dest).values;
    pending_.insert(dest, s);
    return;
  }
  if (values.isEmpty())
    s.values = states().value(dest).values;
  applyState(dest, s);
  Q_EMIT changed();
}

QStringList ArgumentTable::arguments(const QString& results_file) const
{
  return ready_ ? buildCalibrateArguments(flags_, states(), results_file) : QStringList();
}

QStringList ArgumentTable::missingRequired() const
{
  return missingRequiredFlags(flags_, states());
}

QSet<QString> ArgumentTable::selectionFlags() const
{
  QSet<QString> out;
  for (const Flag& f : flags_.flags)
    for (const FlagValue& v : f.values)
      if (v.type == "selection")
        out.insert(f.name);
  return out;
}

ValueEditor* ArgumentTable::editor(const QString& dest, int index) const
{
  const auto it = rows_.constFind(dest);
  return it == rows_.constEnd() ? nullptr : it->editors.value(index, nullptr);
}

void ArgumentTable::setSensors(const QStringList& sensors)
{
  sensors_ = sensors;
  for (const Row& row : rows_)
    for (ValueEditor* e : row.editors)
      e->setSensors(sensors);
}

void ArgumentTable::setDataset(const QStringList& collections, const QString& dataset_path, const QString& ground_truth)
{
  if (!collections.isEmpty())
    collections_ = collections;
  if (!dataset_path.isEmpty())
  {
    dataset_path_ = dataset_path;
    ground_truth_ = ground_truth;  // known together: a dataset without one clears it
  }
  if (ready_)
    applyDataset();
}

void ArgumentTable::setDescription(const QString& description_path)
{
  description_path_ = description_path;
  if (ready_)
    applyDataset();
}

QString ArgumentTable::suggestedOutput() const
{
  const QString folder = !dataset_path_.isEmpty() ? QFileInfo(dataset_path_).absolutePath()
                         : !description_path_.isEmpty() ? QFileInfo(description_path_).absolutePath()
                                                        : QString();
  if (folder.isEmpty())
    return {};
  // demo_robot.urdf -> demo_robot_calibrated.urdf; robot.urdf.xacro -> robot_calibrated.urdf.xacro
  const QFileInfo description(description_path_.isEmpty() ? QStringLiteral("robot.urdf") : description_path_);
  const QString base = description.completeBaseName().section(QLatin1Char('.'), 0, 0);
  const QString suffix = description.fileName().mid(base.size());
  return QDir(folder).filePath(base + QStringLiteral("_calibrated") + (suffix.isEmpty() ? QStringLiteral(".urdf") : suffix));
}

void ArgumentTable::suggest(const QString& dest, const QString& value)
{
  ValueEditor* e = editor(dest);
  if (!e)
    return;
  const QString typed = e->text();
  if (!typed.isEmpty() && typed != auto_values_.value(dest))
    return;  // a value the user gave is never replaced
  auto_values_.insert(dest, value);
  if (typed != value)
    e->setText(value);
  const Row& row = rows_[dest];
  if ((row.item->flags() & Qt::ItemIsUserCheckable) && !touched_.contains(dest))
  {
    const QSignalBlocker block(table_);
    row.item->setCheckState(value.isEmpty() ? Qt::Unchecked : Qt::Checked);  // on by default when there is one
  }
}

bool ArgumentTable::isSuggested(const QString& dest) const
{
  const ValueEditor* e = editor(dest);
  return e && !touched_.contains(dest) && auto_values_.contains(dest) && e->text() == auto_values_.value(dest);
}

void ArgumentTable::applyDataset()
{
  const FlagStates now = states();
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
    for (ValueEditor* e : it->editors)
    {
      e->setCollections(collections_);
      const bool on = now.value(it.key()).on && (it->item->flags() & Qt::ItemIsUserCheckable);
      if (!on && !e->datasetValue().isEmpty())
        e->setText(e->datasetValue());  // pre-filled, not turned on
    }
  if (!dataset_path_.isEmpty())
  {
    suggest(kDatasetDest, dataset_path_);
    suggest(kGroundTruthDest, ground_truth_);
  }
  suggest(kOutputXacroDest, suggestedOutput());
  if (!loading_)
    Q_EMIT changed();
}

}  // namespace atom_rviz_calibration
