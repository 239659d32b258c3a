#pragma once

#include <QMap>
#include <QWidget>

#include <array>
#include <memory>
#include <string>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/common/panel_types.h"

class QCheckBox;
class QDoubleSpinBox;

namespace Ui
{
class InitialEstimateTab;
}

namespace atom_rviz_calibration
{
class MarkerMirror;
class SensorPosesFeed;
class SliderSpinBox;

/**
 * @brief Initial Estimate tab: per-sensor marker visibility/scale, fine pose nudges, save/reset.
 *
 * Moves the set_initial_estimate node's markers as RViz's marker client would (MarkerMirror on
 * /set_initial_estimate) and follows its /set_initial_estimate/poses (SensorPosesFeed: drags in
 * the 3D view, resets; sensors changed since the last save are marked). Save All Poses (every
 * sensor) / Reset Pose / Reset All call the node's Trigger services
 * and show their answer; Show/Hide and Scale go through Get/SetSensorInteractiveMarker. Every
 * call runs on a worker.
 */
class InitialEstimateTab : public QWidget
{
  Q_OBJECT
public:
  /** Axis order of the pose widgets: x y z (metres) roll pitch yaw (degrees). */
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

  /** @brief Start the marker mirror and polling for the back end (call once ROS is up). */
  void initializeRos();

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  BackendLink* backend() { return backend_; }
  MarkerMirror* markers() { return markers_; }
  SensorPosesFeed* poses() { return poses_; }
  QString selectedSensor() const { return selected_; }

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
  struct Row
  {
    SensorInfo info;
    bool anchored = false;
    QCheckBox* show = nullptr;
    QDoubleSpinBox* scale = nullptr;
  };

  void addRow(int r, const SensorInfo& s);
  void onAxisEdited();
  void onMarkerPose(const QString& name, bool first);
  void callTrigger(const std::string& service, const QString& asking, const QString& done_note = QString());
  void onMarkerSettingChanged(const QString& sensor);
  void fetchMarkerSettings();
  void showPose();
  void onChangedSensors(const QStringList& changed);
  bool poseKnown(const QString& sensor) const;
  void updateEnabled();
  void setStatus(const QString& text, bool error = false);

  std::unique_ptr<Ui::InitialEstimateTab> ui_;
  std::array<SliderSpinBox*, 6> axes_{};
  BackendLink* backend_;
  MarkerMirror* markers_;
  SensorPosesFeed* poses_;
  QMap<QString, Row> rows_;
  QString anchored_;
  QString selected_;
  QString pending_selection_;  // from the .rviz config, applied once the sensor exists
  bool trigger_pending_ = false;  // a Save / Reset call is in flight
  bool restoring_ = false;        // setConfig() selects the kept sensor again
  bool hint_shown_ = false;  // the status shows a state hint (not running / waiting) to replace when it clears
  bool ros_ready_ = false;
};

}  // namespace atom_rviz_calibration
