#include "atom_rviz_calibration/tabs/initial_estimate/sensor_poses_feed.h"

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/common/marker_mirror.h"

namespace atom_rviz_calibration
{
SensorPosesFeed::SensorPosesFeed(MarkerMirror* markers, QObject* parent) : QObject(parent), markers_(markers)
{
}

void SensorPosesFeed::initializeRos()
{
  if (queue_)
    return;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  sub_ = nh_.subscribe(kTopic, 5, &SensorPosesFeed::onMessage, this);
}

void SensorPosesFeed::onMessage(const SensorPosesConstPtr& msg)
{
  apply(*msg);
}

void SensorPosesFeed::apply(const SensorPoses& m)
{
  received_ = true;
  QStringList changed;
  for (size_t i = 0; i < m.sensors.size() && i < m.poses.size(); ++i)
  {
    const QString name = QString::fromStdString(m.sensors[i]);
    // The pose is parent_link -> child_link: the frame of the sensor's marker.
    const std::string frame = i < m.parent_links.size() ? m.parent_links[i] : std::string();
    markers_->applyAnnounced(name, frame, m.poses[i]);
    if (i < m.changed_since_save.size() && m.changed_since_save[i])
      changed << name;
  }
  if (changed != changed_)
  {
    changed_ = changed;
    Q_EMIT changedSensors(changed_);
  }
}

}  // namespace atom_rviz_calibration
