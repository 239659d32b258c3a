// Stand-ins for the Collect Data / Initial Estimate views' newer interfaces, in the test process:
// a collect_data that answers get_summary by revision (publishing /collect_data/revision), records
// show_collection, publishes coverage; a set_initial_estimate's /set_initial_estimate/poses.
#pragma once

#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <std_msgs/Int64.h>

#include <atom_rviz_calibration/Coverage.h>
#include <atom_rviz_calibration/GetDataset.h>
#include <atom_rviz_calibration/GetSummary.h>
#include <atom_rviz_calibration/SaveCollection.h>
#include <atom_rviz_calibration/SensorPoses.h>
#include <atom_rviz_calibration/ShowCollection.h>

namespace panel_test
{
using namespace atom_rviz_calibration;

/** Publishes /set_initial_estimate/poses (latched) as set_initial_estimate does. */
class FakeSensorPoses
{
public:
  FakeSensorPoses() : pub_(ros::NodeHandle().advertise<SensorPoses>("/set_initial_estimate/poses", 1, true)) {}
  struct Entry
  {
    std::string sensor, parent;
    double x, y, z;
    bool changed;
  };
  void publish(const std::vector<Entry>& entries)
  {
    SensorPoses m;
    m.header.stamp = ros::Time::now();
    for (const Entry& e : entries)
    {
      geometry_msgs::Pose p;
      p.position.x = e.x;
      p.position.y = e.y;
      p.position.z = e.z;
      p.orientation.w = 1.0;
      m.sensors.push_back(e.sensor);
      m.poses.push_back(p);
      m.parent_links.push_back(e.parent);
      m.child_links.push_back(e.sensor + "_link");
      m.changed_since_save.push_back(e.changed);
    }
    pub_.publish(m);
  }
  bool connected() const { return pub_.getNumSubscribers() > 0; }

private:
  ros::Publisher pub_;
};

/**
 * collect_data's summary interface for @p collections collections of hand_camera (rgb, partial in
 * each 5th), lidar3d (not detected in each 3rd) and, with @p depth, depth_camera (no data in each
 * 4th): get_summary by revision, /collect_data/revision, save_collection (one more collection and
 * revision), show_collection (recorded), /collect_data/coverage.
 */
class FakeSummaryCollectData
{
public:
  FakeSummaryCollectData(int collections, bool depth = false) : depth_(depth)
  {
    ros::NodeHandle nh;
    // Advertised once per process: advertising a topic again in the same node, just after the
    // previous fake unadvertised it, can leave this process's own subscribers unconnected.
    static ros::Publisher revision = nh.advertise<std_msgs::Int64>("/collect_data/revision", 1, true);
    static ros::Publisher coverage = nh.advertise<Coverage>("/collect_data/coverage", 1, true);
    revision_pub_ = revision;
    coverage_pub_ = coverage;
    for (int c = 0; c < collections; ++c)
      addLocked();
    revision_ = 1;
    servers_.push_back(nh.advertiseService<GetSummary::Request, GetSummary::Response>(
        "/collect_data/get_summary", [this](GetSummary::Request& req, GetSummary::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++summary_calls_;
          res.success = true;
          res.revision = revision_;
          res.n_collections = static_cast<int>(rows_.size());
          res.full = req.since_revision == 0;
          std::string out = "[";
          for (const auto& row : rows_)
            if (res.full || row.second.first > req.since_revision)
              out += (out.size() > 1 ? "," : "") + row.second.second;
          res.rows_json = out + "]";
          for (const auto& gone : removed_)
            if (!res.full && gone.second > req.since_revision)
              res.removed.push_back(gone.first);
          return true;
        }));
    // Advertised (the panel's probe looks for it) but never needed while get_summary answers.
    servers_.push_back(nh.advertiseService<GetDataset::Request, GetDataset::Response>(
        "/collect_data/get_dataset", [this](GetDataset::Request&, GetDataset::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++dataset_calls_;
          res.success = false;
          return true;
        }));
    servers_.push_back(nh.advertiseService<SaveCollection::Request, SaveCollection::Response>(
        "/collect_data/save_collection", [this](SaveCollection::Request&, SaveCollection::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++revision_;
          const std::string key = addLocked();
          res.success = true;
          res.message = "saved collection " + key;
          publishRevisionLocked();
          return true;
        }));
    servers_.push_back(nh.advertiseService<ShowCollection::Request, ShowCollection::Response>(
        "/collect_data/show_collection", [this](ShowCollection::Request& req, ShowCollection::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          shown_.push_back({ req.collection_name, req.results_file });
          res.success = req.collection_name.empty() || rows_.count(req.collection_name) > 0;
          res.message = res.success ? "" : "no collection " + req.collection_name;
          return true;
        }));
    std::lock_guard<std::mutex> lock(mutex_);
    publishRevisionLocked();
  }
  /** Delete collection @p key as delete_collection would (a new revision). */
  void remove(const std::string& key)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++revision_;
    rows_.erase(key);
    removed_.push_back({ key, revision_ });
    publishRevisionLocked();
  }
  std::vector<std::pair<std::string, std::string>> shown()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return shown_;
  }
  int datasetCalls()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return dataset_calls_;
  }
  int summaryCalls()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return summary_calls_;
  }
  void publishCoverage(const Coverage& m) { coverage_pub_.publish(m); }
  bool coverageConnected() const { return coverage_pub_.getNumSubscribers() > 0; }

private:
  std::string addLocked()
  {
    const int c = next_++;
    char key[16];
    std::snprintf(key, sizeof(key), "%03d", c);
    std::string row = "{\"key\": \"" + std::string(key) + "\", \"stamp\": " + std::to_string(1000 + c) +
                      ", \"sensors\": {\"hand_camera\": \"" + (c % 5 == 4 ? "partial" : "detected") +
                      "\", \"lidar3d\": \"" + (c % 3 ? "detected" : "not_detected") + "\"";
    if (depth_)
      row += std::string(", \"depth_camera\": \"") + (c % 4 == 3 ? "no_data" : "detected") + "\"";
    row += std::string("}, \"complete\": ") + (c % 3 && !(depth_ && c % 4 == 3) ? "true" : "false") + "}";
    rows_[key] = { revision_, row };
    return key;
  }
  void publishRevisionLocked()
  {
    std_msgs::Int64 m;
    m.data = revision_;
    revision_pub_.publish(m);
  }

  bool depth_;
  ros::Publisher revision_pub_, coverage_pub_;
  std::vector<ros::ServiceServer> servers_;
  std::mutex mutex_;
  std::map<std::string, std::pair<int64_t, std::string>> rows_;  // key -> (revision it changed, row json)
  std::vector<std::pair<std::string, int64_t>> removed_;
  std::vector<std::pair<std::string, std::string>> shown_;
  int64_t revision_ = 0;
  int next_ = 0;
  int summary_calls_ = 0;
  int dataset_calls_ = 0;
};

}  // namespace panel_test
