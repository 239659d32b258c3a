#pragma once

#include <QObject>
#include <QStringList>

#include <string>

#ifndef Q_MOC_RUN
#include <ros/ros.h>

#include <atom_rviz_calibration/SensorPoses.h>
#endif

namespace atom_rviz_calibration
{
class GuiCallbackQueue;
class MarkerMirror;

/**
 * @brief Follows set_initial_estimate's `/set_initial_estimate/poses` (SensorPoses, latched,
 * published on every change: typed, dragged in the 3D view, reset, saved).
 *
 * Each pose is handed to the tab's MarkerMirror as an announced marker pose (so the widgets follow
 * a drag, with the mirror's echo suppression and hold), and the sensors whose pose differs from
 * the last saved one are kept (changed()).
 */
class SensorPosesFeed : public QObject
{
  Q_OBJECT
public:
  static constexpr const char* kTopic = "/set_initial_estimate/poses";

  explicit SensorPosesFeed(MarkerMirror* markers, QObject* parent = nullptr);

  /** @brief Subscribe (call once ROS is up). */
  void initializeRos();
  /** @brief Apply one message (the subscriber calls this; tests may too). */
  void apply(const SensorPoses& msg);

  /** @brief True once a message has arrived. */
  bool received() const { return received_; }
  /** @brief The sensors whose pose differs from the last saved one, in the message's order. */
  const QStringList& changed() const { return changed_; }

Q_SIGNALS:
  /** @brief The set of sensors changed since the last save is now @p sensors. */
  void changedSensors(const QStringList& sensors);

private:
  void onMessage(const SensorPosesConstPtr& msg);

  MarkerMirror* markers_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber sub_;
  QStringList changed_;
  bool received_ = false;
};

}  // namespace atom_rviz_calibration
