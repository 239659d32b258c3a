#include "atom_rviz_calibration/common/marker_mirror.h"

#include <visualization_msgs/InteractiveMarkerFeedback.h>

#include "atom_rviz_calibration/common/backend_link.h"

namespace atom_rviz_calibration
{
MarkerMirror::MarkerMirror(const std::string& server, QObject* parent) : QObject(parent), server_(server)
{
}

MarkerMirror::~MarkerMirror() = default;

void MarkerMirror::initializeRos()
{
  if (ros_ready_)
    return;
  ros_ready_ = true;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  feedback_pub_ = nh_.advertise<visualization_msgs::InteractiveMarkerFeedback>(server_ + "/feedback", 100);
  update_sub_ = nh_.subscribe(server_ + "/update", 100, &MarkerMirror::onUpdate, this);
  init_sub_ = nh_.subscribe(server_ + "/update_full", 10, &MarkerMirror::onInit, this);
}

void MarkerMirror::onUpdate(const visualization_msgs::InteractiveMarkerUpdateConstPtr& msg)
{
  for (const auto& m : msg->markers)
    applyAnnounced(QString::fromStdString(m.name), m.header.frame_id, m.pose);
  for (const auto& p : msg->poses)
    applyAnnounced(QString::fromStdString(p.name), p.header.frame_id, p.pose);
}

void MarkerMirror::onInit(const visualization_msgs::InteractiveMarkerInitConstPtr& msg)
{
  for (const auto& m : msg->markers)
    applyAnnounced(QString::fromStdString(m.name), m.header.frame_id, m.pose);
}

void MarkerMirror::applyAnnounced(const QString& name, const std::string& frame, const geometry_msgs::Pose& pose)
{
  const auto sent = published_.constFind(name);
  if (sent != published_.constEnd() && sent->isValid() && sent->elapsed() < kEchoWindowMs)
    return;  // an echo of an older pose: applying it would make the widgets jump back
  if (hold_ && hold_(name))
    return;  // the user is dragging this marker's widgets
  const bool first = !poses_.contains(name);
  MarkerPose& p = poses_[name];
  if (!frame.empty())
    p.frame = QString::fromStdString(frame);
  p.position = { { pose.position.x, pose.position.y, pose.position.z } };
  p.orientation = { { pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w } };
  Q_EMIT poseChanged(name, first);
}

void MarkerMirror::publishPose(const QString& name, const MarkerPose& pose)
{
  if (!ros_ready_)
    return;
  visualization_msgs::InteractiveMarkerFeedback fb;
  fb.header.frame_id = pose.frame.toStdString();
  fb.header.stamp = ros::Time::now();
  fb.client_id = kClientId;
  fb.marker_name = name.toStdString();
  fb.event_type = visualization_msgs::InteractiveMarkerFeedback::POSE_UPDATE;
  fb.pose.position.x = pose.position[0];
  fb.pose.position.y = pose.position[1];
  fb.pose.position.z = pose.position[2];
  fb.pose.orientation.x = pose.orientation[0];
  fb.pose.orientation.y = pose.orientation[1];
  fb.pose.orientation.z = pose.orientation[2];
  fb.pose.orientation.w = pose.orientation[3];
  feedback_pub_.publish(fb);
  poses_[name] = pose;
  published_[name].start();
}

}  // namespace atom_rviz_calibration
