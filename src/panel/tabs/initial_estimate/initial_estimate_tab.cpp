#include "atom_rviz_calibration/tabs/initial_estimate/initial_estimate_tab.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QSignalBlocker>

#include <cmath>

#include "atom_rviz_calibration/common/marker_mirror.h"
#include "atom_rviz_calibration/common/pose_math.h"
#include "atom_rviz_calibration/common/slider_spin_box.h"
#include "atom_rviz_calibration/tabs/initial_estimate/backend_calls.h"
#include "atom_rviz_calibration/tabs/initial_estimate/sensor_poses_feed.h"
#include "ui_initial_estimate_tab.h"

namespace atom_rviz_calibration
{
using namespace initial_estimate_calls;

namespace
{
constexpr double kDeg = M_PI / 180.0;
constexpr int kTriggerDeadlineMs = 10000;  // saving writes a URDF: allow more than a plain call
const char* kNode = "set_initial_estimate";

}  // namespace

InitialEstimateTab::InitialEstimateTab(QWidget* parent)
  : QWidget(parent)
  , ui_(std::make_unique<Ui::InitialEstimateTab>())
  , backend_(new BackendLink(kNode, "roslaunch atom_rviz_calibration set_initial_estimate.launch", this))
  , markers_(new MarkerMirror("/set_initial_estimate", this))
  , poses_(new SensorPosesFeed(markers_, this))
{
  ui_->setupUi(this);
  axes_ = { ui_->xAxis, ui_->yAxis, ui_->zAxis, ui_->rollAxis, ui_->pitchAxis, ui_->yawAxis };
  const char* names[6] = { "x", "y", "z", "roll", "pitch", "yaw" };
  for (int a = 0; a < 6; ++a)
  {
    // Slider steps: 1 mm for x y z, 0.1 degree for roll pitch yaw.
    if (a < 3)
      axes_[a]->configure(-5.0, 5.0, 3, 0.001, " m", 1000.0);
    else
      axes_[a]->configure(-180.0, 180.0, 1, 0.1, " °", 10.0);
    axes_[a]->setChildNames(names[a]);
    connect(axes_[a], &SliderSpinBox::valueEdited, this, &InitialEstimateTab::onAxisEdited);
  }
  markers_->setHold([this](const QString& name) {
    if (name != selected_)
      return false;
    for (const SliderSpinBox* axis : axes_)
      if (axis->isDragging())
        return true;
    return false;
  });
  connect(markers_, &MarkerMirror::poseChanged, this, &InitialEstimateTab::onMarkerPose);
  connect(poses_, &SensorPosesFeed::changedSensors, this, &InitialEstimateTab::onChangedSensors);

  auto* header = ui_->sensorsTable->horizontalHeader();
  header->setSectionResizeMode(0, QHeaderView::Stretch);
  header->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  header->setSectionResizeMode(2, QHeaderView::ResizeToContents);
  ui_->sensorsTable->verticalHeader()->setDefaultSectionSize(26);

  connect(ui_->sensorsTable, &QTableWidget::itemSelectionChanged, this, &InitialEstimateTab::onSelectionChanged);
  connect(ui_->savePoseButton, &QPushButton::clicked, this, &InitialEstimateTab::onSavePoseClicked);
  connect(ui_->resetPoseButton, &QPushButton::clicked, this, &InitialEstimateTab::onResetPoseClicked);
  connect(ui_->resetAllButton, &QPushButton::clicked, this, &InitialEstimateTab::onResetAllClicked);
  connect(backend_, &BackendLink::availabilityChanged, this, &InitialEstimateTab::onAvailabilityChanged);
  setStatus(QStringLiteral("Checking for %1…").arg(kNode));
  updateEnabled();
}

InitialEstimateTab::~InitialEstimateTab() = default;

void InitialEstimateTab::initializeRos()
{
  if (ros_ready_)
    return;
  ros_ready_ = true;
  markers_->initializeRos();
  poses_->initializeRos();
  backend_->startPolling([]() { return topicIsPublished("/set_initial_estimate/update"); });
}

void InitialEstimateTab::save(rviz::Config config) const
{
  config.mapSetValue("Selected Sensor", selected_);
}

void InitialEstimateTab::load(const rviz::Config& config)
{
  QString sensor;
  if (config.mapGetString("Selected Sensor", &sensor))
  {
    pending_selection_ = sensor;
    selectSensor(sensor);
  }
}

void InitialEstimateTab::setConfig(const ConfigSummary& summary)
{
  const QString keep = selected_.isEmpty() ? pending_selection_ : selected_;
  rows_.clear();
  anchored_ = summary.anchored_sensor;
  {
    const QSignalBlocker block(ui_->sensorsTable);
    ui_->sensorsTable->clearContents();
    ui_->sensorsTable->setRowCount(summary.sensors.size());
  }
  for (int r = 0; r < summary.sensors.size(); ++r)
    addRow(r, summary.sensors[r]);
  onChangedSensors(poses_->changed());
  const QString was = selected_;
  selected_.clear();
  restoring_ = true;  // choosing the kept sensor again is no change of the layout
  selectSensor(rows_.contains(keep) ? keep : QString());
  onSelectionChanged();
  restoring_ = false;
  if (selected_ != was && !was.isEmpty())
    Q_EMIT settingsChanged();
  if (backend_->available())
    fetchMarkerSettings();
  updateEnabled();
}

void InitialEstimateTab::addRow(int r, const SensorInfo& s)
{
  Row row;
  row.info = s;
  row.anchored = s.name == anchored_;
  auto* item = new QTableWidgetItem(row.anchored ? s.name + "  (anchored)" : s.name);
  item->setData(Qt::UserRole, s.name);
  item->setToolTip(row.anchored ? "Anchored sensor: it stays fixed during calibration, so it has no marker."
                                : QStringLiteral("%1 — marker in frame %2").arg(s.modality, s.parent_link));
  if (row.anchored)
    item->setFlags(Qt::NoItemFlags);  // greyed out and not selectable
  ui_->sensorsTable->setItem(r, 0, item);

  auto* cell = new QWidget;
  auto* lay = new QHBoxLayout(cell);
  lay->setContentsMargins(0, 0, 0, 0);
  lay->setAlignment(Qt::AlignCenter);
  row.show = new QCheckBox(cell);
  row.show->setObjectName("show_" + s.name);
  row.show->setChecked(true);
  row.show->setToolTip("Show or hide this sensor's marker");
  lay->addWidget(row.show);
  ui_->sensorsTable->setCellWidget(r, 1, cell);

  row.scale = new QDoubleSpinBox;
  row.scale->setObjectName("scale_" + s.name);
  row.scale->setRange(0.05, 10.0);
  row.scale->setSingleStep(0.05);
  row.scale->setDecimals(2);
  row.scale->setValue(0.5);
  row.scale->setKeyboardTracking(false);
  row.scale->setFrame(false);
  row.scale->setToolTip("Size of this sensor's marker");
  ui_->sensorsTable->setCellWidget(r, 2, row.scale);

  const QString name = s.name;
  connect(row.show, &QCheckBox::toggled, this, [this, name]() { onMarkerSettingChanged(name); });
  connect(row.scale, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
          [this, name]() { onMarkerSettingChanged(name); });
  rows_.insert(s.name, row);
}

void InitialEstimateTab::selectSensor(const QString& sensor)
{
  for (int r = 0; r < ui_->sensorsTable->rowCount(); ++r)
  {
    QTableWidgetItem* item = ui_->sensorsTable->item(r, 0);
    if (item && item->data(Qt::UserRole).toString() == sensor)
    {
      if (item->flags() & Qt::ItemIsSelectable)
        ui_->sensorsTable->selectRow(r);
      return;
    }
  }
  ui_->sensorsTable->clearSelection();
}

void InitialEstimateTab::onSelectionChanged()
{
  QString sensor;
  for (auto* item : ui_->sensorsTable->selectedItems())
    if (item->column() == 0)
      sensor = item->data(Qt::UserRole).toString();
  if (sensor == selected_ && !sensor.isEmpty())
    return;
  selected_ = sensor;
  if (!sensor.isEmpty())
    pending_selection_.clear();
  ui_->selectedSensorLabel->setText(
      QStringLiteral("Selected sensor: <b>%1</b>").arg(sensor.isEmpty() ? QStringLiteral("(none)") : sensor.toHtmlEscaped()));
  showPose();
  updateEnabled();
  if (!restoring_)
    Q_EMIT settingsChanged();
}

bool InitialEstimateTab::poseKnown(const QString& sensor) const
{
  return rows_.contains(sensor) && markers_->known(sensor);
}

void InitialEstimateTab::showPose()
{
  const MarkerPose p = poseKnown(selected_) ? markers_->pose(selected_) : MarkerPose{};
  const Rpy rpy = rpyFromQuaternion(p.orientation);
  const double values[6] = { p.position[0], p.position[1], p.position[2],
                             rpy.roll / kDeg, rpy.pitch / kDeg, rpy.yaw / kDeg };
  for (int a = 0; a < 6; ++a)
    axes_[a]->setValue(values[a]);  // never re-published: following the marker is not an edit
}

void InitialEstimateTab::onAxisEdited()
{
  if (!rows_.contains(selected_) || rows_[selected_].anchored || !poseKnown(selected_))
    return;
  MarkerPose p = markers_->pose(selected_);
  if (p.frame.isEmpty())
    p.frame = rows_[selected_].info.parent_link;
  p.position = { { axes_[X]->value(), axes_[Y]->value(), axes_[Z]->value() } };
  p.orientation = quaternionFromRpy({ axes_[Roll]->value() * kDeg, axes_[Pitch]->value() * kDeg, axes_[Yaw]->value() * kDeg });
  markers_->publishPose(selected_, p);
}

void InitialEstimateTab::onMarkerPose(const QString& name, bool first)
{
  if (name == selected_)
    showPose();
  if (first && rows_.contains(name))
    updateEnabled();
}

// ---------------------------------------------------------------- Save / Reset (Trigger services)

void InitialEstimateTab::callTrigger(const std::string& service, const QString& asking, const QString& done_note)
{
  trigger_pending_ = true;
  updateEnabled();
  setStatus(asking);
  backend_->call([service](ServiceClients& c) { return computeTrigger(c, service); },
                 [this, done_note](const CallResult& r) {
                   trigger_pending_ = false;
                   updateEnabled();  // first: the answer below must not be replaced by a state hint
                   if (r.ok)
                     setStatus(QStringLiteral("%1: %2%3")
                                   .arg(kNode, r.message.isEmpty() ? QStringLiteral("done") : r.message, done_note));
                   else if (r.answered)
                     setStatus(QStringLiteral("%1 refused: %2").arg(kNode, r.message.isEmpty() ? "no reason given" : r.message),
                               true);
                   else
                     setStatus(r.message, true);
                 },
                 kTriggerDeadlineMs);
}

void InitialEstimateTab::onChangedSensors(const QStringList& changed)
{
  for (int r = 0; r < ui_->sensorsTable->rowCount(); ++r)
  {
    QTableWidgetItem* item = ui_->sensorsTable->item(r, 0);
    const QString name = item ? item->data(Qt::UserRole).toString() : QString();
    if (!rows_.contains(name) || rows_[name].anchored)
      continue;
    const bool is_changed = changed.contains(name);
    item->setText(is_changed ? name + QStringLiteral("  ● changed") : name);
    item->setData(Qt::UserRole + 1, is_changed);
  }
  ui_->savePoseButton->setToolTip(
      QStringLiteral("Write every sensor's current pose into the initial-estimate description (%1)")
          .arg(changed.isEmpty() ? QStringLiteral("no sensor changed since the last save")
                                 : QStringLiteral("changed since the last save: ") + changed.join(", ")));
}

void InitialEstimateTab::onSavePoseClicked()
{
  const QStringList changed = poses_->changed();
  QString what = QStringLiteral("Saving every sensor's pose");
  if (poses_->received())
    what += changed.isEmpty() ? QStringLiteral(" (none changed since the last save)…")
                              : QStringLiteral(" (changed since the last save: %1)…").arg(changed.join(", "));
  else
    what += QStringLiteral("…");
  const QString note = changed.isEmpty() ? QStringLiteral(" (every sensor)")
                                         : QStringLiteral(" (every sensor; changed: %1)").arg(changed.join(", "));
  callTrigger("/set_initial_estimate/save_poses", what, note);
}

void InitialEstimateTab::onResetAllClicked()
{
  callTrigger("/set_initial_estimate/reset_all_poses", "Resetting every sensor to its last saved pose…");
}

void InitialEstimateTab::onResetPoseClicked()
{
  if (selected_.isEmpty())
  {
    setStatus("Select a sensor in the table first.", true);
    return;
  }
  callTrigger(sensorService(selected_, "reset_pose"), QStringLiteral("Resetting %1 to its last saved pose…").arg(selected_));
}

// ---------------------------------------------------------------- marker settings

void InitialEstimateTab::onAvailabilityChanged(bool available)
{
  if (available)
  {
    setStatus(QStringLiteral("%1 is running.").arg(kNode));
    fetchMarkerSettings();
  }
  else
    setStatus(backend_->notRunningMessage(), true);
  updateEnabled();
}

void InitialEstimateTab::fetchMarkerSettings()
{
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
  {
    if (it->anchored)
      continue;
    const QString sensor = it.key();
    const std::string service = sensorService(sensor, "get_sensor_interactive_marker");
    backend_->call([service](ServiceClients& c) { return computeGetMarker(c, service); },
                   [this, sensor](const CallResult& r) {
                     if (!rows_.contains(sensor))
                       return;
                     if (!r.ok)
                     {
                       setStatus(QStringLiteral("%1: %2").arg(sensor, r.message), true);
                       return;
                     }
                     const QVariantList v = r.payload.toList();
                     Row& row = rows_[sensor];
                     const QSignalBlocker b1(row.show);
                     const QSignalBlocker b2(row.scale);
                     row.show->setChecked(v.value(0).toBool());
                     row.scale->setValue(v.value(1).toDouble());
                   });
  }
}

void InitialEstimateTab::onMarkerSettingChanged(const QString& sensor)
{
  if (!rows_.contains(sensor))
    return;
  const Row& row = rows_[sensor];
  const bool visible = row.show->isChecked();
  const float scale = static_cast<float>(row.scale->value());
  const std::string service = sensorService(sensor, "set_sensor_interactive_marker");
  backend_->call([service, visible, scale](ServiceClients& c) { return computeSetMarker(c, service, visible, scale); },
                 [this, sensor](const CallResult& r) {
                   if (!r.ok)
                     setStatus(QStringLiteral("Could not change the marker of %1: %2")
                                   .arg(sensor, r.message.isEmpty() ? "no reason given" : r.message),
                               true);
                   else
                     setStatus(QStringLiteral("Marker of %1 updated.").arg(sensor));
                 });
}

// ---------------------------------------------------------------- state

void InitialEstimateTab::updateEnabled()
{
  const bool up = backend_->available();
  const Row* row = rows_.contains(selected_) ? &rows_[selected_] : nullptr;
  const bool known = poseKnown(selected_);
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
  {
    it->show->setEnabled(up && !it->anchored);
    it->scale->setEnabled(up && !it->anchored);
  }
  ui_->poseGroup->setEnabled(up && row && !row->anchored && known);
  ui_->savePoseButton->setEnabled(up && !trigger_pending_);
  ui_->resetAllButton->setEnabled(up && !trigger_pending_);
  ui_->resetPoseButton->setEnabled(up && !trigger_pending_ && row && !row->anchored);
  if (trigger_pending_)
    return;  // the status line waits for the node's answer

  QString hint;
  if (backend_->known() && !up)
    hint = backend_->notRunningMessage();
  else if (rows_.isEmpty())
    hint = "Load a config in the Configuration tab to list the sensors.";
  else if (up && row && !known)
    hint = QStringLiteral("Waiting for the marker pose of %1 from %2…").arg(selected_, kNode);
  if (!hint.isEmpty())
    setStatus(hint, backend_->known() && !up);
  else if (hint_shown_)
    setStatus(known && row && !row->anchored
                  ? QStringLiteral("%1 follows its marker: drag it in the 3D view or nudge it here.").arg(selected_)
                  : QStringLiteral("%1 is running.").arg(kNode));
  hint_shown_ = !hint.isEmpty();
}

void InitialEstimateTab::setStatus(const QString& text, bool error)
{
  ui_->statusLabel->setText(text);
  ui_->statusLabel->setStyleSheet(error ? "color: #c62828;" : "");
}

}  // namespace atom_rviz_calibration
