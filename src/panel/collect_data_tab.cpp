#include "atom_rviz_calibration/collect_data_tab.h"

#include <QDoubleSpinBox>
#include <QHeaderView>
#include <QMessageBox>
#include <QSet>
#include <QSignalBlocker>
#include <QSlider>
#include <QTreeWidgetItem>

#include <cmath>

#include <atom_rviz_calibration/DeleteCollection.h>
#include <atom_rviz_calibration/GetDataset.h>
#include <atom_rviz_calibration/SaveCollection.h>
#include <visualization_msgs/InteractiveMarkerFeedback.h>

#include "ui_collect_data_tab.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr double kSliderScale = 100;  // slider units (cm) per metre
constexpr qint64 kEchoWindowMs = 300;
const char* kNode = "collect_data";
const QColor kBad(0xc6, 0x28, 0x28);
const QColor kGood(0x2e, 0x7d, 0x32);
}  // namespace

CollectDataTab::CollectDataTab(QWidget* parent)
  : QWidget(parent)
  , ui_(std::make_unique<Ui::CollectDataTab>())
  , backend_(new BackendLink(kNode, "roslaunch atom_rviz_calibration collect_data.launch", this))
{
  ui_->setupUi(this);
  sliders_ = { ui_->seedXSlider, ui_->seedYSlider, ui_->seedZSlider };
  spins_ = { ui_->seedXSpin, ui_->seedYSpin, ui_->seedZSpin };
  for (int a = 0; a < 3; ++a)
  {
    QSlider* slider = sliders_[a];
    QDoubleSpinBox* spin = spins_[a];
    connect(slider, &QSlider::valueChanged, this, [spin](int v) { spin->setValue(v / kSliderScale); });
    connect(spin, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, slider, a](double v) {
      const QSignalBlocker block(slider);
      slider->setValue(static_cast<int>(std::lround(v * kSliderScale)));
      onSeedSpinChanged(a, v);
    });
  }
  auto* header = ui_->collectionsTree->header();
  header->setStretchLastSection(false);
  header->setSectionResizeMode(0, QHeaderView::Stretch);
  header->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  header->setSectionResizeMode(2, QHeaderView::ResizeToContents);

  connect(ui_->saveButton, &QPushButton::clicked, this, &CollectDataTab::onSaveClicked);
  connect(ui_->deleteButton, &QPushButton::clicked, this, &CollectDataTab::onDeleteClicked);
  connect(ui_->refreshButton, &QPushButton::clicked, this, &CollectDataTab::onRefreshClicked);
  connect(ui_->collectionsTree, &QTreeWidget::itemSelectionChanged, this, &CollectDataTab::onTreeSelectionChanged);
  connect(ui_->seedSensorCombo, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
          &CollectDataTab::onSeedSensorChanged);
  connect(backend_, &BackendLink::availabilityChanged, this, &CollectDataTab::onAvailabilityChanged);
  connect(backend_, &BackendLink::busyChanged, this, [this](bool busy) {
    busy_ = busy;
    updateEnabled();
  });
  since_publish_.invalidate();
  setStatus(QStringLiteral("Checking for %1…").arg(kNode));
  updateEnabled();
}

CollectDataTab::~CollectDataTab() = default;

void CollectDataTab::initializeRos()
{
  if (ros_ready_)
    return;
  ros_ready_ = true;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  feedback_pub_ = nh_.advertise<visualization_msgs::InteractiveMarkerFeedback>("/data_labeler/feedback", 100);
  update_sub_ = nh_.subscribe("/data_labeler/update", 100, &CollectDataTab::onMarkerUpdate, this);
  init_sub_ = nh_.subscribe("/data_labeler/update_full", 10, &CollectDataTab::onMarkerInit, this);
  backend_->startPolling([]() { return serviceIsAdvertised("/collect_data/get_dataset"); });
}

void CollectDataTab::save(rviz::Config config) const
{
  config.mapSetValue("Seed Sensor", ui_->seedSensorCombo->currentText());
}

void CollectDataTab::load(const rviz::Config& config)
{
  config.mapGetString("Seed Sensor", &pending_seed_sensor_);
}

void CollectDataTab::setConfig(const ConfigSummary& summary)
{
  sensors_ = summary.sensors;
  const QString keep =
      ui_->seedSensorCombo->currentText().isEmpty() ? pending_seed_sensor_ : ui_->seedSensorCombo->currentText();
  {
    const QSignalBlocker block(ui_->seedSensorCombo);
    ui_->seedSensorCombo->clear();
    for (const SensorInfo& s : sensors_)
      if (s.isLidar())
      {
        ui_->seedSensorCombo->addItem(QStringLiteral("%1 (%2)").arg(s.name, s.modality), s.name);
        Seed& seed = seeds_[s.name];
        if (seed.frame.isEmpty())
          seed.frame = s.link;
      }
    const int i = ui_->seedSensorCombo->findData(keep);
    ui_->seedSensorCombo->setCurrentIndex(i >= 0 ? i : 0);
  }
  onSeedSensorChanged();
}

void CollectDataTab::onSaveClicked()
{
  setStatus("Saving a collection…");
  backend_->call(&CollectDataTab::computeSave, [this](const CallResult& r) { onSaveDone(r); });
}

CallResult CollectDataTab::computeSave(ServiceClients& clients)
{
  SaveCollection srv;
  CallResult r = clients.call("/collect_data/save_collection", srv);
  if (r.answered)
  {
    r.ok = srv.response.success;
    r.message = QString::fromStdString(srv.response.message);
  }
  return r;
}

void CollectDataTab::onSaveDone(const CallResult& r)
{
  if (r.ok)
    setStatus(r.message.isEmpty() ? QStringLiteral("Collection saved.") : r.message);
  else
    setStatus(QStringLiteral("Save Collection failed: %1").arg(r.message.isEmpty() ? "no reason given" : r.message), true);
  if (!r.timed_out)
    onRefreshClicked();
}

void CollectDataTab::onDeleteClicked()
{
  if (selected_.isEmpty())
  {
    QMessageBox::warning(this, "Delete Collection", "No collection is selected: select one in the tree first.");
    return;
  }
  const QString collection = selected_;
  const auto answer = QMessageBox::question(
      this, "Delete Collection", QStringLiteral("Are you sure you want to delete collection %1?").arg(collection),
      QMessageBox::Yes | QMessageBox::No, QMessageBox::No);
  if (answer != QMessageBox::Yes)
    return;
  setStatus(QStringLiteral("Deleting collection %1…").arg(collection));
  const std::string name = collection.toStdString();
  backend_->call([name](ServiceClients& c) { return computeDelete(c, name); },
                 [this, collection](const CallResult& r) { onDeleteDone(collection, r); });
}

CallResult CollectDataTab::computeDelete(ServiceClients& clients, const std::string& collection)
{
  DeleteCollection srv;
  srv.request.collection_name = collection;
  CallResult r = clients.call("/collect_data/delete_collection", srv);
  if (r.answered)
  {
    r.ok = srv.response.success;
    r.message = QString::fromStdString(srv.response.message);
  }
  return r;
}

void CollectDataTab::onDeleteDone(const QString& collection, const CallResult& r)
{
  if (r.ok)
    setStatus(r.message.isEmpty() ? QStringLiteral("Collection %1 deleted.").arg(collection) : r.message);
  else
    setStatus(QStringLiteral("Could not delete collection %1: %2")
                  .arg(collection, r.message.isEmpty() ? "no reason given" : r.message),
              true);
  if (!r.timed_out)
    onRefreshClicked();
}

void CollectDataTab::onRefreshClicked()
{
  backend_->call(&CollectDataTab::computeRefresh, [this](const CallResult& r) { onRefreshDone(r); });
}

CallResult CollectDataTab::computeRefresh(ServiceClients& clients)
{
  GetDataset srv;
  CallResult r = clients.call("/collect_data/get_dataset", srv);
  if (!r.answered)
    return r;
  if (!srv.response.success)
  {
    r.message = "collect_data has no dataset to give (get_dataset answered success: false)";
    return r;
  }
  // Parsing a dataset of many collections takes a while: do it here, off the GUI thread.
  const DatasetSummary summary = summariseDataset(QByteArray::fromStdString(srv.response.dataset_json));
  r.ok = summary.ok;
  r.message = summary.error;
  r.payload = QVariant::fromValue(summary);
  return r;
}

void CollectDataTab::onRefreshDone(const CallResult& r)
{
  if (!r.ok)
  {
    setStatus(QStringLiteral("Could not read the dataset: %1").arg(r.message), true);
    return;
  }
  dataset_ = r.payload.value<DatasetSummary>();
  showDataset();
  QStringList names;
  for (const CollectionSummary& c : dataset_.collections)
    names << c.name;
  Q_EMIT datasetChanged(names, dataset_.dataset_path);
}

void CollectDataTab::showDataset()
{
  QTreeWidget* tree = ui_->collectionsTree;
  QSet<QString> expanded;
  for (int i = 0; i < tree->topLevelItemCount(); ++i)
    if (tree->topLevelItem(i)->isExpanded())
      expanded.insert(tree->topLevelItem(i)->data(0, Qt::UserRole).toString());
  const QString keep = selected_;
  const bool first_fill = tree->topLevelItemCount() == 0;
  const int had = tree->topLevelItemCount();
  const bool many_patterns = dataset_.patterns.size() > 1;

  const QSignalBlocker block(tree);
  tree->setUpdatesEnabled(false);
  tree->clear();
  QTreeWidgetItem* to_select = nullptr;
  for (const CollectionSummary& c : dataset_.collections)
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
  // Open the newest collection when the tree first fills or grew (a save): what was just labelled.
  if ((first_fill || tree->topLevelItemCount() > had) && tree->topLevelItemCount() > 0)
    tree->topLevelItem(tree->topLevelItemCount() - 1)->setExpanded(true);
  tree->setUpdatesEnabled(true);
  selected_.clear();
  if (to_select)
  {
    to_select->setSelected(true);
    selected_ = keep;
  }
  ui_->countLabel->setText(QStringLiteral("Collections: %1").arg(dataset_.collections.size()));
  ui_->selectedCollectionLabel->setText(
      QStringLiteral("Selected collection: %1").arg(selected_.isEmpty() ? QStringLiteral("(none)") : selected_));
}

void CollectDataTab::onTreeSelectionChanged()
{
  const auto items = ui_->collectionsTree->selectedItems();
  selected_ = items.isEmpty() ? QString() : items.first()->data(0, Qt::UserRole).toString();
  ui_->selectedCollectionLabel->setText(
      QStringLiteral("Selected collection: %1").arg(selected_.isEmpty() ? QStringLiteral("(none)") : selected_));
}

void CollectDataTab::onSeedSensorChanged()
{
  showSeed();
  updateEnabled();
  Q_EMIT settingsChanged();
}

void CollectDataTab::showSeed()
{
  const QString sensor = ui_->seedSensorCombo->currentData().toString();
  const Seed seed = seeds_.value(sensor);
  for (int a = 0; a < 3; ++a)
  {
    const QSignalBlocker b1(spins_[a]);
    const QSignalBlocker b2(sliders_[a]);
    spins_[a]->setValue(seed.position[a]);
    sliders_[a]->setValue(static_cast<int>(std::lround(seed.position[a] * kSliderScale)));
  }
}

void CollectDataTab::onSeedSpinChanged(int axis, double value)
{
  const QString sensor = ui_->seedSensorCombo->currentData().toString();
  if (!ros_ready_ || !seeds_.contains(sensor) || !seeds_[sensor].known)
    return;
  Seed& seed = seeds_[sensor];
  seed.position[axis] = value;
  visualization_msgs::InteractiveMarkerFeedback fb;
  fb.header.frame_id = seed.frame.toStdString();
  fb.header.stamp = ros::Time::now();
  fb.client_id = kClientId;
  fb.marker_name = sensor.toStdString();
  fb.event_type = visualization_msgs::InteractiveMarkerFeedback::POSE_UPDATE;
  fb.pose.position.x = seed.position[0];
  fb.pose.position.y = seed.position[1];
  fb.pose.position.z = seed.position[2];
  fb.pose.orientation.x = seed.orientation[0];
  fb.pose.orientation.y = seed.orientation[1];
  fb.pose.orientation.z = seed.orientation[2];
  fb.pose.orientation.w = seed.orientation[3];
  feedback_pub_.publish(fb);
  since_publish_.start();
}

void CollectDataTab::onMarkerUpdate(const visualization_msgs::InteractiveMarkerUpdateConstPtr& msg)
{
  for (const auto& m : msg->markers)
    applyMarkerPose(m.name, m.header.frame_id, m.pose);
  for (const auto& p : msg->poses)
    applyMarkerPose(p.name, p.header.frame_id, p.pose);
}

void CollectDataTab::onMarkerInit(const visualization_msgs::InteractiveMarkerInitConstPtr& msg)
{
  for (const auto& m : msg->markers)
    applyMarkerPose(m.name, m.header.frame_id, m.pose);
}

void CollectDataTab::applyMarkerPose(const std::string& name_std, const std::string& frame,
                                     const geometry_msgs::Pose& pose)
{
  const QString name = QString::fromStdString(name_std);
  if (!seeds_.contains(name))
    return;
  const bool current = name == ui_->seedSensorCombo->currentData().toString();
  if (current)
  {
    bool dragging = false;
    for (auto* s : sliders_)
      dragging = dragging || s->isSliderDown();
    if (dragging || (since_publish_.isValid() && since_publish_.elapsed() < kEchoWindowMs))
      return;  // an echo of an older pose: applying it would make the widgets jump back
  }
  Seed& seed = seeds_[name];
  const bool first = !seed.known;
  seed.known = true;
  if (!frame.empty())
    seed.frame = QString::fromStdString(frame);
  seed.position[0] = pose.position.x;
  seed.position[1] = pose.position.y;
  seed.position[2] = pose.position.z;
  seed.orientation[0] = pose.orientation.x;
  seed.orientation[1] = pose.orientation.y;
  seed.orientation[2] = pose.orientation.z;
  seed.orientation[3] = pose.orientation.w;
  if (current)
  {
    showSeed();
    if (first)
      updateEnabled();
  }
}

void CollectDataTab::onAvailabilityChanged(bool available)
{
  if (available)
  {
    setStatus(QStringLiteral("%1 is running.").arg(kNode));
    onRefreshClicked();
  }
  else
    setStatus(backend_->notRunningMessage(), true);
  updateEnabled();
}

void CollectDataTab::updateEnabled()
{
  const bool up = backend_->available();
  ui_->saveButton->setEnabled(up && !busy_);
  ui_->deleteButton->setEnabled(up && !busy_);
  ui_->refreshButton->setEnabled(up && !busy_);
  const QString sensor = ui_->seedSensorCombo->currentData().toString();
  const bool seed_ok = up && seeds_.value(sensor).known;
  for (int a = 0; a < 3; ++a)
  {
    sliders_[a]->setEnabled(seed_ok);
    spins_[a]->setEnabled(seed_ok);
  }
  ui_->seedSensorCombo->setEnabled(ui_->seedSensorCombo->count() > 0);
  QString tip;
  if (ui_->seedSensorCombo->count() == 0)
    tip = "No LiDAR in the loaded config (or no config loaded).";
  else if (up && !seed_ok)
    tip = QStringLiteral("Waiting for the seed marker of %1 from data_labeler…").arg(sensor);
  ui_->seedGroup->setToolTip(tip);
}

void CollectDataTab::setStatus(const QString& text, bool error)
{
  ui_->statusLabel->setText(text);
  ui_->statusLabel->setStyleSheet(error ? "color: #c62828;" : "");
}

}  // namespace atom_rviz_calibration
