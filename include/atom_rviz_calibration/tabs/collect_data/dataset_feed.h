#pragma once

#include <QMetaType>
#include <QObject>
#include <QStringList>

#ifndef Q_MOC_RUN
#include <ros/ros.h>
#include <std_msgs/Int64.h>
#endif

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/common/dataset_summary.h"

namespace atom_rviz_calibration
{
class GuiCallbackQueue;

/** @brief What changed in collect_data's dataset since the last update. */
struct DatasetUpdate
{
  bool full = true;        ///< summary.collections is every collection (else only the changed ones)
  DatasetSummary summary;  ///< sensors, patterns, path, ground truth and the (changed) collections
  QStringList removed;     ///< collections deleted since the last update (when !full)
  qint64 revision = 0;     ///< the store's revision (0: from get_dataset, which has none)
  int n_collections = 0;   ///< collections in the dataset now
  bool from_summary = false;  ///< answered by get_summary (else get_dataset)
};

/**
 * @brief Keeps the Collect Data tab's view of the dataset current, without ever moving the whole
 * dataset when the node can say what changed.
 *
 * With `/collect_data/get_summary` (GetSummary) it asks for what changed since the revision it has
 * (the first time: everything), whenever `/collect_data/revision` (std_msgs/Int64, latched) moves
 * past it and on refresh(); without it (an older collect_data) it reads `/collect_data/get_dataset`.
 * Calls and JSON parsing run on the BackendLink's worker; a refresh asked while one is in flight
 * runs once that one is done.
 */
class DatasetFeed : public QObject
{
  Q_OBJECT
public:
  static constexpr const char* kSummary = "/collect_data/get_summary";
  static constexpr const char* kRevision = "/collect_data/revision";

  DatasetFeed(BackendLink* link, QObject* parent = nullptr);

  /** @brief Subscribe to the revision topic (call once ROS is up). */
  void initializeRos();
  /** @brief Ask now (what changed; everything when @p full). */
  void refresh(bool full = false);
  /** @brief The config's sensors, in order (labels are shown in this order). */
  void setSensorOrder(const QStringList& sensors) { sensor_order_ = sensors; }
  /** @brief collect_data went away: the next answer replaces everything. */
  void reset();

  qint64 revision() const { return revision_; }
  /** @brief True when the node answers get_summary (known after the first answer). */
  bool usesSummary() const { return uses_summary_; }

Q_SIGNALS:
  void updated(const atom_rviz_calibration::DatasetUpdate& update);
  void failed(const QString& message);

private:
  static CallResult computeSummary(ServiceClients& clients, qint64 since, const QStringList& order, bool probe);
  static CallResult computeDataset(ServiceClients& clients);
  void onRevision(const std_msgs::Int64ConstPtr& msg);
  void onDone(const CallResult& r);

  BackendLink* link_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber sub_;
  QStringList sensor_order_;
  QString dataset_path_;  // with get_summary: collect_data's ~output, read once
  QString ground_truth_;
  qint64 revision_ = 0;       // what the panel shows
  qint64 announced_ = 0;      // the newest revision the node announced
  bool in_flight_ = false;
  bool again_ = false;
  bool again_full_ = false;
  bool uses_summary_ = false;
  bool summary_known_ = false;  // whether the node has get_summary has been asked
};

}  // namespace atom_rviz_calibration

Q_DECLARE_METATYPE(atom_rviz_calibration::DatasetUpdate)
