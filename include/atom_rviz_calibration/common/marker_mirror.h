#pragma once

#include <QElapsedTimer>
#include <QMap>
#include <QObject>
#include <QString>

#include <array>
#include <functional>
#include <string>

#ifndef Q_MOC_RUN
#include <geometry_msgs/Pose.h>
#include <ros/ros.h>
#include <visualization_msgs/InteractiveMarkerInit.h>
#include <visualization_msgs/InteractiveMarkerUpdate.h>
#endif

namespace atom_rviz_calibration
{
class GuiCallbackQueue;

/** @brief Where an interactive marker is: its frame and its pose in that frame (metres, ROS quaternion). */
struct MarkerPose
{
  QString frame;
  std::array<double, 3> position{ { 0.0, 0.0, 0.0 } };
  std::array<double, 4> orientation{ { 0.0, 0.0, 0.0, 1.0 } };  ///< x y z w
};

/**
 * @brief The panel's copy of one interactive-marker server's markers, and the way to move them.
 *
 * Follows `<server>/update` and `<server>/update_full` as RViz's own marker client does (on the
 * GUI thread) and publishes POSE_UPDATE feedback on `<server>/feedback`. Echo suppression: for
 * a short while after this panel moved a marker, and while a hold predicate says the user is
 * dragging its widgets, the server's (older) poses of that marker are ignored, so the widgets
 * never jump back and no feedback loop starts.
 */
class MarkerMirror : public QObject
{
  Q_OBJECT
public:
  /** Marker client id of the feedback the panel publishes. */
  static constexpr const char* kClientId = "/rviz/atom_calibration_panel";
  /** After publishing a pose, the server's poses of that marker are ignored for this long (ms). */
  static constexpr qint64 kEchoWindowMs = 300;

  /** @param server topic namespace of the marker server, e.g. "/set_initial_estimate" */
  explicit MarkerMirror(const std::string& server, QObject* parent = nullptr);
  ~MarkerMirror() override;

  /** @brief Subscribe and advertise (call once ROS is up). */
  void initializeRos();

  /** @brief While @p hold(name) is true, announced poses of marker @p name are ignored. */
  void setHold(std::function<bool(const QString& name)> hold) { hold_ = std::move(hold); }

  /** @brief True once the server has announced marker @p name. */
  bool known(const QString& name) const { return poses_.contains(name); }
  /** @brief The last pose of @p name (announced, or published here); identity when unknown. */
  MarkerPose pose(const QString& name) const { return poses_.value(name); }

  /** @brief Move marker @p name to @p pose (POSE_UPDATE feedback) and remember it as its pose. */
  void publishPose(const QString& name, const MarkerPose& pose);

  /** @brief Apply one announced pose, as a message from the server would (the subscribers call this). */
  void applyAnnounced(const QString& name, const std::string& frame, const geometry_msgs::Pose& pose);

Q_SIGNALS:
  /** @brief The server moved marker @p name (not emitted for this panel's own poses); @p first: newly known. */
  void poseChanged(const QString& name, bool first);

private:
  void onUpdate(const visualization_msgs::InteractiveMarkerUpdateConstPtr& msg);
  void onInit(const visualization_msgs::InteractiveMarkerInitConstPtr& msg);

  std::string server_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Publisher feedback_pub_;
  ros::Subscriber update_sub_, init_sub_;
  std::function<bool(const QString&)> hold_;
  QMap<QString, MarkerPose> poses_;
  QMap<QString, QElapsedTimer> published_;  ///< when this panel last moved each marker
  bool ros_ready_ = false;
};

}  // namespace atom_rviz_calibration
