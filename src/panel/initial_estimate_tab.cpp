#include "atom_rviz_calibration/initial_estimate_tab.h"

#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QSignalBlocker>
#include <QSlider>

#include <cmath>

#include <atom_rviz_calibration/GetSensorInteractiveMarker.h>
#include <atom_rviz_calibration/SetSensorInteractiveMarker.h>
#include <visualization_msgs/InteractiveMarkerFeedback.h>

#include "ui_initial_estimate_tab.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr double kDeg = M_PI / 180.0;
// Slider units per spin-box unit: millimetres for x y z, tenths of a degree for roll pitch yaw.
constexpr double kSliderScale[6] = { 1000, 1000, 1000, 10, 10, 10 };
// After publishing a nudge, ignore the server's echoes of older poses for this long (ms).
constexpr qint64 kEchoWindowMs = 300;
const char* kNode = "set_initial_estimate";

std::string serviceName(const QString& sensor, const char* what)
{
  return "/set_initial_estimate/" + sensor.toStdString() + "/" + what;
}
}  // namespace

InitialEstimateTab::InitialEstimateTab(QWidget* parent)
  : QWidget(parent)
  , ui_(std::make_unique<Ui::InitialEstimateTab>())
  , backend_(new BackendLink(kNode, "roslaunch atom_rviz_calibration set_initial_estimate.launch", this))
{
  ui_->setupUi(this);
  sliders_ = { ui_->xSlider, ui_->ySlider, ui_->zSlider, ui_->rollSlider, ui_->pitchSlider, ui_->yawSlider };
  spins_ = { ui_->xSpin, ui_->ySpin, ui_->zSpin, ui_->rollSpin, ui_->pitchSpin, ui_->yawSpin };
  for (int a = 0; a < 6; ++a)
  {
    QSlider* slider = sliders_[a];
    QDoubleSpinBox* spin = spins_[a];
    connect(slider, &QSlider::valueChanged, this, [spin, a](int v) { spin->setValue(v / kSliderScale[a]); });
    connect(spin, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, slider, a](double v) {
      const QSignalBlocker block(slider);
      slider->setValue(static_cast<int>(std::lround(v * kSliderScale[a])));
      onAxisSpinChanged(a, v);
    });
  }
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
  since_publish_.invalidate();
  setStatus(QStringLiteral("Checking for %1…").arg(kNode));
  updateEnabled();
}

InitialEstimateTab::~InitialEstimateTab() = default;

void InitialEstimateTab::initializeRos()
{
  if (ros_ready_)
    return;
  ros_ready_ = true;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  feedback_pub_ = nh_.advertise<visualization_msgs::InteractiveMarkerFeedback>("/set_initial_estimate/feedback", 100);
  update_sub_ = nh_.subscribe("/set_initial_estimate/update", 100, &InitialEstimateTab::onMarkerUpdate, this);
  init_sub_ = nh_.subscribe("/set_initial_estimate/update_full", 10, &InitialEstimateTab::onMarkerInit, this);
  status_sub_ = nh_.subscribe("/set_initial_estimate/status", 10, &InitialEstimateTab::onBackendStatus, this);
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
  QMap<QString, Row> old = rows_;
  rows_.clear();
  anchored_ = summary.anchored_sensor;
  {
    const QSignalBlocker block(ui_->sensorsTable);
    ui_->sensorsTable->clearContents();
    ui_->sensorsTable->setRowCount(summary.sensors.size());
  }
  int r = 0;
  for (const SensorInfo& s : summary.sensors)
  {
    Row row;
    row.info = s;
    row.anchored = s.name == anchored_;
    row.frame = s.parent_link;
    if (old.contains(s.name) && old[s.name].pose_known)
    {
      row.pose_known = true;
      row.pose = old[s.name].pose;
    }
    else if (marker_poses_.contains(s.name))
    {
      // The server's (latched) update_full usually arrives before the config has loaded.
      row.pose_known = true;
      row.pose = marker_poses_[s.name];
    }
    if (marker_frames_.contains(s.name))
      row.frame = marker_frames_[s.name];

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
    ++r;
  }
  selected_.clear();
  selectSensor(rows_.contains(keep) ? keep : QString());
  onSelectionChanged();
  if (backend_->available())
    fetchMarkerSettings();
  updateEnabled();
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
  const auto items = ui_->sensorsTable->selectedItems();
  QString sensor;
  for (auto* item : items)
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
  Q_EMIT settingsChanged();
}

void InitialEstimateTab::showPose()
{
  const Row* row = rows_.contains(selected_) ? &rows_[selected_] : nullptr;
  const Pose p = row && row->pose_known ? row->pose : Pose{};
  const double values[6] = { p.x, p.y, p.z, p.rpy.roll / kDeg, p.rpy.pitch / kDeg, p.rpy.yaw / kDeg };
  for (int a = 0; a < 6; ++a)
  {
    const QSignalBlocker b1(spins_[a]);
    const QSignalBlocker b2(sliders_[a]);
    spins_[a]->setValue(values[a]);
    sliders_[a]->setValue(static_cast<int>(std::lround(values[a] * kSliderScale[a])));
  }
}

void InitialEstimateTab::onAxisSpinChanged(int axis, double value)
{
  if (!rows_.contains(selected_))
    return;
  Row& row = rows_[selected_];
  if (row.anchored || !row.pose_known)
    return;
  switch (axis)
  {
    case X:
      row.pose.x = value;
      break;
    case Y:
      row.pose.y = value;
      break;
    case Z:
      row.pose.z = value;
      break;
    case Roll:
      row.pose.rpy.roll = value * kDeg;
      break;
    case Pitch:
      row.pose.rpy.pitch = value * kDeg;
      break;
    case Yaw:
      row.pose.rpy.yaw = value * kDeg;
      break;
  }
  publishPose(selected_);
}

void InitialEstimateTab::publishPose(const QString& sensor)
{
  if (!ros_ready_ || !rows_.contains(sensor))
    return;
  const Row& row = rows_[sensor];
  visualization_msgs::InteractiveMarkerFeedback fb;
  fb.header.frame_id = row.frame.toStdString();
  fb.header.stamp = ros::Time::now();
  fb.client_id = kClientId;
  fb.marker_name = sensor.toStdString();
  fb.event_type = visualization_msgs::InteractiveMarkerFeedback::POSE_UPDATE;
  fb.pose.position.x = row.pose.x;
  fb.pose.position.y = row.pose.y;
  fb.pose.position.z = row.pose.z;
  const auto q = quaternionFromRpy(row.pose.rpy);
  fb.pose.orientation.x = q[0];
  fb.pose.orientation.y = q[1];
  fb.pose.orientation.z = q[2];
  fb.pose.orientation.w = q[3];
  feedback_pub_.publish(fb);
  since_publish_.start();
}

void InitialEstimateTab::publishMenu(const QString& marker, uint32_t entry)
{
  if (!ros_ready_)
    return;
  visualization_msgs::InteractiveMarkerFeedback fb;
  fb.header.frame_id = marker_frames_.value(marker).toStdString();
  fb.header.stamp = ros::Time::now();
  fb.client_id = kClientId;
  fb.marker_name = marker.toStdString();
  fb.event_type = visualization_msgs::InteractiveMarkerFeedback::MENU_SELECT;
  fb.menu_entry_id = entry;
  fb.pose.orientation.w = 1.0;
  feedback_pub_.publish(fb);
  since_menu_.start();
}

void InitialEstimateTab::onBackendStatus(const std_msgs::StringConstPtr& msg)
{
  // Menu actions have no reply; the node says what it did on its latched status topic. Only an
  // answer to this panel's own request is shown (the latched one from before is not news).
  if (!since_menu_.isValid() || since_menu_.elapsed() > 10000)
    return;
  const QString text = QString::fromStdString(msg->data);
  setStatus(QStringLiteral("set_initial_estimate: %1").arg(text), text.startsWith("not saved"));
}

void InitialEstimateTab::onSavePoseClicked()
{
  publishMenu("menu", 1);
  setStatus("Asked set_initial_estimate to save the sensors configuration.");
}

void InitialEstimateTab::onResetAllClicked()
{
  publishMenu("menu", 2);
  setStatus("Asked set_initial_estimate to reset every sensor to its last saved pose.");
}

void InitialEstimateTab::onResetPoseClicked()
{
  if (selected_.isEmpty())
  {
    setStatus("Select a sensor in the table first.", true);
    return;
  }
  publishMenu(selected_ + "_menu", 1);
  setStatus(QStringLiteral("Asked set_initial_estimate to reset %1 to its last saved pose.").arg(selected_));
}

void InitialEstimateTab::onMarkerUpdate(const visualization_msgs::InteractiveMarkerUpdateConstPtr& msg)
{
  for (const auto& m : msg->markers)
    applyMarkerPose(m.name, m.header.frame_id, m.pose);
  for (const auto& p : msg->poses)
    applyMarkerPose(p.name, p.header.frame_id, p.pose);
}

void InitialEstimateTab::onMarkerInit(const visualization_msgs::InteractiveMarkerInitConstPtr& msg)
{
  for (const auto& m : msg->markers)
    applyMarkerPose(m.name, m.header.frame_id, m.pose);
}

void InitialEstimateTab::applyMarkerPose(const std::string& name_std, const std::string& frame,
                                         const geometry_msgs::Pose& pose)
{
  const QString name = QString::fromStdString(name_std);
  if (!frame.empty())
    marker_frames_.insert(name, QString::fromStdString(frame));
  Pose announced;
  announced.x = pose.position.x;
  announced.y = pose.position.y;
  announced.z = pose.position.z;
  announced.rpy = rpyFromQuaternion({ pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w });
  marker_poses_.insert(name, announced);
  if (!rows_.contains(name))
    return;
  Row& row = rows_[name];
  if (name == selected_)
  {
    // While the user drags a slider, or just after a nudge, the server echoes older poses:
    // applying them would make the widgets jump back (and a feedback loop could start).
    bool dragging = false;
    for (auto* s : sliders_)
      dragging = dragging || s->isSliderDown();
    if (dragging || (since_publish_.isValid() && since_publish_.elapsed() < kEchoWindowMs))
      return;
  }
  if (!frame.empty())
    row.frame = QString::fromStdString(frame);
  row.pose = announced;
  const bool first = !row.pose_known;
  row.pose_known = true;
  if (name == selected_)
  {
    showPose();  // signals blocked: following the marker never re-publishes
    if (first)
      updateEnabled();
  }
}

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

CallResult InitialEstimateTab::computeGetMarker(ServiceClients& clients, const std::string& service)
{
  GetSensorInteractiveMarker srv;
  CallResult r = clients.call(service, srv);
  if (r.answered)
  {
    r.ok = true;
    r.payload = QVariantList{ static_cast<bool>(srv.response.visible), static_cast<double>(srv.response.scale) };
  }
  return r;
}

CallResult InitialEstimateTab::computeSetMarker(ServiceClients& clients, const std::string& service, bool visible,
                                                float scale)
{
  SetSensorInteractiveMarker srv;
  srv.request.visible = visible;
  srv.request.scale = scale;
  CallResult r = clients.call(service, srv);
  if (r.answered)
  {
    r.ok = srv.response.success;
    r.message = QString::fromStdString(srv.response.message);
  }
  return r;
}

void InitialEstimateTab::fetchMarkerSettings()
{
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
  {
    if (it->anchored)
      continue;
    const QString sensor = it.key();
    const std::string service = serviceName(sensor, "get_sensor_interactive_marker");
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
  const std::string service = serviceName(sensor, "set_sensor_interactive_marker");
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

void InitialEstimateTab::updateEnabled()
{
  const bool up = backend_->available();
  const Row* row = rows_.contains(selected_) ? &rows_[selected_] : nullptr;
  const bool can_move = up && row && !row->anchored && row->pose_known;
  for (auto it = rows_.begin(); it != rows_.end(); ++it)
  {
    it->show->setEnabled(up && !it->anchored);
    it->scale->setEnabled(up && !it->anchored);
  }
  ui_->poseGroup->setEnabled(can_move);
  ui_->savePoseButton->setEnabled(up);
  ui_->resetAllButton->setEnabled(up);
  ui_->resetPoseButton->setEnabled(up && row && !row->anchored);

  QString hint;
  if (backend_->known() && !up)
    hint = backend_->notRunningMessage();
  else if (rows_.isEmpty())
    hint = "Load a config in the Configuration tab to list the sensors.";
  else if (up && row && !row->pose_known)
    hint = QStringLiteral("Waiting for the marker pose of %1 from %2…").arg(selected_, kNode);
  if (!hint.isEmpty())
    setStatus(hint, backend_->known() && !up);
  else if (hint_shown_)
    setStatus(row && row->pose_known && !row->anchored
                  ? QStringLiteral("%1 follows its marker: drag it in the 3D view or nudge it here.").arg(selected_)
                  : QStringLiteral("%1 is running.").arg(kNode));
  hint_shown_ = !hint.isEmpty();
}

void InitialEstimateTab::setStatus(const QString& text, bool error)
{
  status_ = text;
  status_error_ = error;
  ui_->statusLabel->setText(text);
  ui_->statusLabel->setStyleSheet(error ? "color: #c62828;" : "");
}

}  // namespace atom_rviz_calibration
