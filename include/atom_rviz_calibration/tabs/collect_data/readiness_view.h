#pragma once

#include <QElapsedTimer>
#include <QMap>
#include <QObject>
#include <QString>
#include <QTimer>

#ifndef Q_MOC_RUN
#include <ros/ros.h>

#include "atom_rviz_calibration/common/collect_readiness.h"
#endif

class QCheckBox;
class QGridLayout;
class QGroupBox;
class QLabel;

namespace atom_rviz_calibration
{
class BackendLink;
class GuiCallbackQueue;

/** @brief How one sensor's "ready to save" light shows. */
enum class Light
{
  Ready,        ///< detected, still and fresh (green)
  NotDetected,  ///< fresh but the pattern is not detected: no veto, but the collection is incomplete (amber)
  Blocked,      ///< moving, stale or no data: a save is refused (red)
  Off           ///< no state (grey)
};

/** @brief The light of a sensor from its readiness flags. */
Light lightOf(bool detected, bool still, bool fresh);

/**
 * @brief The Collect Data tab's live "ready to save" view: one light per sensor from
 * /collect_data/readiness (reason as tooltip and beside it), the overall state, and the
 * auto-save switch (/collect_data/set_auto_save, std_srvs/SetBool).
 *
 * The switch shows the node's auto_save field; toggling it asks the node, and the node's next
 * message shows what it did. Without the topic (or the service) the view says so and is disabled.
 */
class ReadinessView : public QObject
{
  Q_OBJECT
public:
  /** A readiness older than this (ms) is shown as stale. */
  static constexpr qint64 kStaleMs = 3000;

  ReadinessView(QGroupBox* group, QLabel* summary, QCheckBox* auto_save, BackendLink* backend,
                QObject* parent = nullptr);

  /** @brief Subscribe to /collect_data/readiness (call once ROS is up). */
  void initializeRos();
  /** @brief collect_data came up or went away (the tab's availability probe). */
  void setAvailable(bool available);

  /** @brief Show @p msg (the subscriber calls this; tests may too). */
  void apply(const ReadinessMsg& msg);

  bool received() const { return received_; }
  bool ready() const { return ready_; }
  bool autoSave() const { return auto_save_; }
  /** @brief The light shown for @p sensor (Off when it is not listed). */
  Light light(const QString& sensor) const { return lights_.value(sensor, Light::Off); }

Q_SIGNALS:
  /** @brief A line for the tab's status line (the node's answer to the switch). */
  void status(const QString& text, bool error);
  /** @brief The node's auto_save field changed (the tab refreshes the tree while it is on). */
  void autoSaveChanged(bool on);

private:
  void onMessage(const ReadinessMsgConstPtr& msg);
  void onSwitchClicked(bool on);
  void probeService();
  void tick();
  void clearLights();
  void showSummary(const QString& text, const QString& colour);
  void updateSwitch();

  QGroupBox* group_;
  QLabel* summary_;
  QCheckBox* switch_;
  BackendLink* backend_;
  QGridLayout* grid_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber sub_;
  QTimer tick_;
  QElapsedTimer since_msg_;   // since the last message
  QElapsedTimer since_up_;    // since collect_data came up
  QMap<QString, Light> lights_;
  QString last_message_;
  bool available_ = false;
  bool received_ = false;
  bool ready_ = false;
  bool auto_save_ = false;
  bool service_ = false;       // /collect_data/set_auto_save is advertised
  bool switch_pending_ = false;  // a set_auto_save call is in flight
  bool ros_ready_ = false;
};

}  // namespace atom_rviz_calibration
