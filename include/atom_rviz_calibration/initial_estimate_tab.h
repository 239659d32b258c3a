#pragma once

#include <QElapsedTimer>
#include <QMap>
#include <QWidget>

#include <array>
#include <memory>

#ifndef Q_MOC_RUN
#include <ros/ros.h>
#include <rviz/config.h>
#include <std_msgs/String.h>
#include <visualization_msgs/InteractiveMarkerInit.h>
#include <visualization_msgs/InteractiveMarkerUpdate.h>
#endif

#include "atom_rviz_calibration/backend_link.h"
#include "atom_rviz_calibration/panel_types.h"
#include "atom_rviz_calibration/pose_math.h"

class QCheckBox;
class QDoubleSpinBox;
class QSlider;

namespace Ui
{
class InitialEstimateTab;
}

namespace atom_rviz_calibration
{
/**
 * @brief Initial Estimate tab: per-sensor marker visibility/scale, fine pose nudges, save/reset.
 *
 * Talks to the set_initial_estimate node exactly as RViz's interactive-marker client would:
 * POSE_UPDATE / MENU_SELECT feedback on /set_initial_estimate/feedback, and follows the markers
 * through /set_initial_estimate/update (+ update_full) without re-publishing what it receives.
 * Show/Hide and Scale go through the Get/SetSensorInteractiveMarker services on a worker.
 */
class InitialEstimateTab : public QWidget
{
  Q_OBJECT
public:
  /** Axis order of the pose widgets. */
  enum Axis
  {
    X,
    Y,
    Z,
    Roll,
    Pitch,
    Yaw
  };

  explicit InitialEstimateTab(QWidget* parent = nullptr);
  ~InitialEstimateTab() override;

  /** @brief Create publisher, subscribers and start polling for the back end (call once ROS is up). */
  void initializeRos();

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  BackendLink* backend() { return backend_; }
  QString selectedSensor() const { return selected_; }

  /** Marker client id used in the feedback this tab publishes. */
  static constexpr const char* kClientId = "/rviz/atom_calibration_panel";

public Q_SLOTS:
  /** @brief Rebuild the sensors table from a freshly loaded config. */
  void setConfig(const atom_rviz_calibration::ConfigSummary& summary);
  /** @brief Select @p sensor in the table (empty: none). */
  void selectSensor(const QString& sensor);

Q_SIGNALS:
  void settingsChanged();

private Q_SLOTS:
  void onSelectionChanged();
  void onSavePoseClicked();
  void onResetPoseClicked();
  void onResetAllClicked();
  void onAvailabilityChanged(bool available);

private:
  struct Pose
  {
    double x = 0, y = 0, z = 0;
    Rpy rpy;
  };
  struct Row
  {
    SensorInfo info;
    bool anchored = false;
    QCheckBox* show = nullptr;
    QDoubleSpinBox* scale = nullptr;
    bool pose_known = false;
    Pose pose;
    QString frame;  // the marker's frame (from the server), else the config's parent_link
  };

  static CallResult computeGetMarker(ServiceClients& clients, const std::string& service);
  static CallResult computeSetMarker(ServiceClients& clients, const std::string& service, bool visible, float scale);

  void onAxisSpinChanged(int axis, double value);
  void onMarkerSettingChanged(const QString& sensor);
  void fetchMarkerSettings();
  void onMarkerUpdate(const visualization_msgs::InteractiveMarkerUpdateConstPtr& msg);
  void onMarkerInit(const visualization_msgs::InteractiveMarkerInitConstPtr& msg);
  void onBackendStatus(const std_msgs::StringConstPtr& msg);
  void applyMarkerPose(const std::string& name, const std::string& frame, const geometry_msgs::Pose& pose);
  void showPose();
  void publishPose(const QString& sensor);
  void publishMenu(const QString& marker, uint32_t entry);
  void updateEnabled();
  void setStatus(const QString& text, bool error = false);

  std::unique_ptr<Ui::InitialEstimateTab> ui_;
  std::array<QSlider*, 6> sliders_{};
  std::array<QDoubleSpinBox*, 6> spins_{};
  BackendLink* backend_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Publisher feedback_pub_;
  ros::Subscriber update_sub_, init_sub_, status_sub_;
  QElapsedTimer since_menu_;  // a Save/Reset was asked for: show the node's answer on /set_initial_estimate/status
  QMap<QString, Row> rows_;
  QMap<QString, QString> marker_frames_;  // every marker the server announced -> its frame
  QMap<QString, Pose> marker_poses_;      // … and its last pose (it may come before the config)
  QString anchored_;
  QString selected_;
  QString pending_selection_;  // from the .rviz config, applied once the sensor exists
  QElapsedTimer since_publish_;
  QString status_;
  bool status_error_ = false;
  bool hint_shown_ = false;  // the status shows a state hint (not running / waiting) to replace when it clears
  bool ros_ready_ = false;
};

}  // namespace atom_rviz_calibration
