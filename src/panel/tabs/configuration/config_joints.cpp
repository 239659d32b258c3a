#include "atom_rviz_calibration/tabs/configuration/config_joints.h"

#include <QAction>
#include <QComboBox>
#include <QCompleter>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QPushButton>
#include <QRegularExpression>
#include <QStringListModel>
#include <QTableWidget>
#include <QToolButton>
#include <QVBoxLayout>

namespace atom_rviz_calibration
{
namespace
{
const char* kInvalidStyle = "border: 2px solid #d9534f; border-radius: 3px;";
const QColor kProblemColour(0xc6, 0x28, 0x28);

bool validName(const QString& name)
{
  static const QRegularExpression valid(QStringLiteral("^[A-Za-z_][A-Za-z0-9_\\-/]*$"));
  return valid.match(name).hasMatch();
}

QTableWidget* newTable(const QStringList& headers, const QString& name)
{
  auto* t = new QTableWidget(0, headers.size());
  t->setObjectName(name);
  t->setHorizontalHeaderLabels(headers);
  t->verticalHeader()->setVisible(false);
  t->verticalHeader()->setDefaultSectionSize(26);
  t->setSelectionBehavior(QAbstractItemView::SelectRows);
  t->setSelectionMode(QAbstractItemView::SingleSelection);
  t->setEditTriggers(QAbstractItemView::NoEditTriggers);
  t->horizontalHeader()->setStretchLastSection(true);
  t->setMinimumHeight(110);
  return t;
}

QString rowName(QTableWidget* t, int row)
{
  return t->item(row, 0) ? t->item(row, 0)->text() : QString();
}

int findRow(QTableWidget* t, const QString& name)
{
  for (int r = 0; r < t->rowCount(); ++r)
    if (rowName(t, r) == name)
      return r;
  return -1;
}
}  // namespace

const QStringList& ConfigJointsPage::jointParameters()
{
  static const QStringList params{ "origin_x",   "origin_y",   "origin_z",     "origin_roll",
                                   "origin_pitch", "origin_yaw", "position_bias" };
  return params;
}

ConfigJointsPage::ConfigJointsPage(QWidget* parent)
  : QWidget(parent)
  , joints_(newTable({ "Joint", "Parameters to calibrate" }, "jointsTable"))
  , tfs_(newTable({ "Name", "Parent link", "Child link" }, "additionalTfsTable"))
  , joint_name_(new QComboBox)
  , add_joint_(new QPushButton("Add joint"))
  , remove_joint_(new QPushButton("Remove"))
  , add_tf_(new QPushButton("Add transform…"))
  , remove_tf_(new QPushButton("Remove"))
  , note_(new QLabel)
{
  setObjectName("jointsPage");
  joint_name_->setObjectName("jointNameCombo");
  joint_name_->setEditable(true);
  joint_name_->setInsertPolicy(QComboBox::NoInsert);
  joint_name_->setToolTip("A joint of the description (type to filter; any name can be typed)");
  joint_name_->lineEdit()->setPlaceholderText("joint name");
  add_joint_->setObjectName("addJointButton");
  remove_joint_->setObjectName("removeJointButton");
  add_tf_->setObjectName("addTfButton");
  remove_tf_->setObjectName("removeTfButton");
  note_->setObjectName("jointsNoteLabel");
  note_->setWordWrap(true);
  note_->setStyleSheet("color: #757575;");
  note_->setText("calibrate -jsf / -jpsf choose among these joints and parameters, -atsf among the transforms.");
  tfs_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  joints_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  auto* joints_box = new QGroupBox("Joints (origin_x … origin_yaw in m / rad, position_bias)");
  auto* jl = new QVBoxLayout(joints_box);
  jl->addWidget(joints_);
  auto* jb = new QHBoxLayout;
  jb->addWidget(joint_name_, 1);
  jb->addWidget(add_joint_);
  jb->addWidget(remove_joint_);
  jl->addLayout(jb);
  auto* tfs_box = new QGroupBox("Additional transforms (parent_link → child_link)");
  auto* tl = new QVBoxLayout(tfs_box);
  tl->addWidget(tfs_);
  auto* tb = new QHBoxLayout;
  tb->addStretch(1);
  tb->addWidget(add_tf_);
  tb->addWidget(remove_tf_);
  tl->addLayout(tb);
  layout->addWidget(joints_box);
  layout->addWidget(tfs_box);
  layout->addWidget(note_);
  layout->addStretch(1);
  setEnabled(false);

  connect(add_joint_, &QPushButton::clicked, this, [this]() {
    const QString why = addJoint(joint_name_->currentText());
    note_->setText(why.isEmpty() ? QString() : QStringLiteral("Not added: %1.").arg(why));
    note_->setStyleSheet(why.isEmpty() ? "color: #757575;" : "color: #c62828;");
    if (why.isEmpty())
      joint_name_->setCurrentText(QString());
  });
  connect(joint_name_->lineEdit(), &QLineEdit::returnPressed, add_joint_, &QPushButton::click);
  connect(remove_joint_, &QPushButton::clicked, this, &ConfigJointsPage::removeSelectedJoint);
  connect(add_tf_, &QPushButton::clicked, this, [this]() {
    bool ok = false;
    const QString name = QInputDialog::getText(this, "Add transform", "Name of the transform (e.g. pattern_mount):",
                                               QLineEdit::Normal, QString(), &ok);
    if (!ok || name.trimmed().isEmpty())
      return;
    const QString why = addTransform(name);
    note_->setText(why.isEmpty() ? QStringLiteral("Fill in its parent and child links.") : QStringLiteral("Not added: %1.").arg(why));
    note_->setStyleSheet(why.isEmpty() ? "color: #757575;" : "color: #c62828;");
  });
  connect(remove_tf_, &QPushButton::clicked, this, &ConfigJointsPage::removeSelectedTransform);
}

void ConfigJointsPage::setConfig(const QJsonObject& joints, const QJsonObject& additional_tfs)
{
  loading_ = true;
  joints_->setRowCount(0);
  tfs_->setRowCount(0);
  for (auto it = joints.begin(); it != joints.end(); ++it)
  {
    QStringList params;
    for (const QJsonValue& p : it.value().toObject().value("params_to_calibrate").toArray())
      params << p.toString();
    addJointRow(it.key(), params);
  }
  for (auto it = additional_tfs.begin(); it != additional_tfs.end(); ++it)
  {
    const QJsonObject o = it.value().toObject();
    addTransformRow(it.key(), o.value("parent_link").toString(), o.value("child_link").toString());
  }
  problems_.clear();
  loading_ = false;
  setEnabled(true);
}

void ConfigJointsPage::setDescription(const QStringList& links, const QJsonArray& joints)
{
  links_ = links;
  const QString now = joint_name_->currentText();
  joint_name_->clear();
  for (const QJsonValue& j : joints)
  {
    const QJsonObject o = j.toObject();
    joint_name_->addItem(o.value("name").toString());
    joint_name_->setItemData(joint_name_->count() - 1,
                             QStringLiteral("%1: %2 → %3").arg(o.value("type").toString(), o.value("parent").toString(),
                                                               o.value("child").toString()),
                             Qt::ToolTipRole);
  }
  joint_name_->setCurrentText(now);
  if (joint_name_->completer())
    joint_name_->completer()->setFilterMode(Qt::MatchContains);
  for (QLineEdit* edit : tfs_->findChildren<QLineEdit*>())
    if (auto* c = edit->completer())
      if (auto* model = qobject_cast<QStringListModel*>(c->model()))
        model->setStringList(links_);
}

QWidget* ConfigJointsPage::frameEdit(const QString& text, const QString& name)
{
  auto* edit = new QLineEdit(text);
  edit->setObjectName(name);
  edit->setFrame(false);
  auto* completer = new QCompleter(new QStringListModel(links_, edit), edit);
  completer->setCaseSensitivity(Qt::CaseInsensitive);
  completer->setFilterMode(Qt::MatchContains);
  edit->setCompleter(completer);
  edit->setToolTip("A link of the description (type to choose one)");
  connect(edit, &QLineEdit::textEdited, this, &ConfigJointsPage::emitTransforms);
  connect(completer, QOverload<const QString&>::of(&QCompleter::activated), this, &ConfigJointsPage::emitTransforms);
  return edit;
}

void ConfigJointsPage::addJointRow(const QString& name, const QStringList& params)
{
  const int row = joints_->rowCount();
  joints_->insertRow(row);
  joints_->setItem(row, 0, new QTableWidgetItem(name));
  auto* button = new QToolButton;
  button->setObjectName("jointParams_" + name);
  button->setPopupMode(QToolButton::InstantPopup);
  button->setToolButtonStyle(Qt::ToolButtonTextOnly);
  button->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Preferred);
  auto* menu = new QMenu(button);
  for (const QString& p : jointParameters())
  {
    QAction* a = menu->addAction(p);
    a->setObjectName(QStringLiteral("jointParam_%1_%2").arg(name, p));
    a->setCheckable(true);
    a->setChecked(params.contains(p));
    connect(a, &QAction::toggled, this, [this, name]() {
      refreshJointButton(findRow(joints_, name));
      emitJoints();
    });
  }
  button->setMenu(menu);
  joints_->setCellWidget(row, 1, button);
  refreshJointButton(row);
}

void ConfigJointsPage::refreshJointButton(int row)
{
  auto* button = qobject_cast<QToolButton*>(joints_->cellWidget(row, 1));
  if (!button)
    return;
  QStringList on;
  for (QAction* a : button->menu()->actions())
    if (a->isChecked())
      on << a->text();
  button->setText(on.isEmpty() ? QStringLiteral("(none: choose)") : on.join(", "));
  button->setToolTip(QStringLiteral("Parameters of %1 that calibrate estimates: click to choose").arg(rowName(joints_, row)));
}

void ConfigJointsPage::addTransformRow(const QString& name, const QString& parent, const QString& child)
{
  const int row = tfs_->rowCount();
  tfs_->insertRow(row);
  tfs_->setItem(row, 0, new QTableWidgetItem(name));
  tfs_->setCellWidget(row, 1, frameEdit(parent, "tfParent_" + name));
  tfs_->setCellWidget(row, 2, frameEdit(child, "tfChild_" + name));
}

QString ConfigJointsPage::addJoint(const QString& raw, const QStringList& params)
{
  const QString name = raw.trimmed();
  if (!validName(name))
    return QStringLiteral("'%1' is not a joint name").arg(name);
  if (findRow(joints_, name) >= 0)
    return QStringLiteral("joint '%1' is listed already").arg(name);
  addJointRow(name, params);
  joints_->selectRow(joints_->rowCount() - 1);
  emitJoints();
  return {};
}

QString ConfigJointsPage::addTransform(const QString& raw, const QString& parent_link, const QString& child_link)
{
  const QString name = raw.trimmed();
  if (!validName(name))
    return QStringLiteral("'%1' is not a name: use letters, digits and _").arg(name);
  if (findRow(tfs_, name) >= 0)
    return QStringLiteral("there is a transform '%1' already").arg(name);
  addTransformRow(name, parent_link, child_link);
  tfs_->selectRow(tfs_->rowCount() - 1);
  emitTransforms();
  return {};
}

void ConfigJointsPage::removeSelectedJoint()
{
  const int row = joints_->currentRow();
  if (row < 0)
    return;
  joints_->removeRow(row);
  emitJoints();
}

void ConfigJointsPage::removeSelectedTransform()
{
  const int row = tfs_->currentRow();
  if (row < 0)
    return;
  tfs_->removeRow(row);
  emitTransforms();
}

void ConfigJointsPage::setParameter(const QString& joint, const QString& param, bool on)
{
  if (auto* a = findChild<QAction*>(QStringLiteral("jointParam_%1_%2").arg(joint, param)))
    a->setChecked(on);
}

QJsonObject ConfigJointsPage::joints() const
{
  QJsonObject out;
  for (int r = 0; r < joints_->rowCount(); ++r)
  {
    QJsonArray params;
    if (auto* button = qobject_cast<QToolButton*>(joints_->cellWidget(r, 1)))
      for (QAction* a : button->menu()->actions())
        if (a->isChecked())
          params.append(a->text());
    out.insert(rowName(joints_, r), QJsonObject{ { "params_to_calibrate", params } });
  }
  return out;
}

QJsonObject ConfigJointsPage::additionalTfs() const
{
  QJsonObject out;
  for (int r = 0; r < tfs_->rowCount(); ++r)
  {
    auto text = [this, r](int c) {
      auto* e = qobject_cast<QLineEdit*>(tfs_->cellWidget(r, c));
      const QString t = e ? e->text().trimmed() : QString();
      return t.isEmpty() ? QJsonValue(QJsonValue::Null) : QJsonValue(t);
    };
    out.insert(rowName(tfs_, r), QJsonObject{ { "parent_link", text(1) }, { "child_link", text(2) } });
  }
  return out;
}

void ConfigJointsPage::emitJoints()
{
  if (loading_)
    return;
  // The marks of the edited mapping no longer hold: the check that follows sets them again.
  for (const QString& k : problems_.keys())
    if (k == "joints" || k.startsWith("joints."))
      problems_.remove(k);
  markRows(joints_, "joints");
  Q_EMIT edited("joints", joints());
}

void ConfigJointsPage::emitTransforms()
{
  if (loading_)
    return;
  for (const QString& k : problems_.keys())
    if (k == "additional_tfs" || k.startsWith("additional_tfs."))
      problems_.remove(k);
  markRows(tfs_, "additional_tfs");
  Q_EMIT edited("additional_tfs", additionalTfs());
}

void ConfigJointsPage::setProblems(const QJsonArray& problems)
{
  problems_.clear();
  for (const QJsonValue& p : problems)
  {
    const QString key = p.toObject().value("key").toString();
    if (key.startsWith("joints") || key.startsWith("additional_tfs"))
      problems_.insert(key, p.toObject().value("message").toString());
  }
  markRows(joints_, "joints");
  markRows(tfs_, "additional_tfs");
}

void ConfigJointsPage::markRows(QTableWidget* table, const QString& scope)
{
  for (int r = 0; r < table->rowCount(); ++r)
  {
    const QString prefix = scope + '.' + rowName(table, r);
    QStringList messages;
    for (auto it = problems_.begin(); it != problems_.end(); ++it)
      if (it.key() == prefix || it.key().startsWith(prefix + '.'))
        messages << QStringLiteral("%1: %2").arg(it.key(), it.value());
    QTableWidgetItem* item = table->item(r, 0);
    item->setForeground(messages.isEmpty() ? QBrush() : QBrush(kProblemColour));
    item->setToolTip(messages.join('\n'));
    item->setData(Qt::UserRole, !messages.isEmpty());
    for (int c = 1; c < table->columnCount(); ++c)
      if (QWidget* w = table->cellWidget(r, c))
      {
        const QString field = c == 1 && scope == "additional_tfs" ? "parent_link"
                              : c == 2                            ? "child_link"
                                                                  : "params_to_calibrate";
        bool bad = false;
        for (auto it = problems_.begin(); it != problems_.end(); ++it)
          bad = bad || it.key() == prefix + '.' + field || it.key() == prefix;
        w->setStyleSheet(bad ? kInvalidStyle : "");
        w->setProperty("invalid", bad);
      }
  }
}

int ConfigJointsPage::markedRows() const
{
  int n = 0;
  for (QTableWidget* t : { joints_, tfs_ })
    for (int r = 0; r < t->rowCount(); ++r)
      n += t->item(r, 0)->data(Qt::UserRole).toBool() ? 1 : 0;
  return n;
}

}  // namespace atom_rviz_calibration
