// Qt-level tests of the panel's tabs against recording ROS servers/subscribers in this process.
// Run by test/ros/panel_tabs.test (rostest: it provides the master). QT_QPA_PLATFORM=offscreen.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenu>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>
#include <QTreeWidget>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <ros/ros.h>
#include <std_msgs/String.h>
#include <rviz/config.h>
#include <visualization_msgs/InteractiveMarkerFeedback.h>
#include <visualization_msgs/InteractiveMarkerUpdate.h>

#include <atom_rviz_calibration/DeleteCollection.h>
#include <atom_rviz_calibration/GetDataset.h>
#include <atom_rviz_calibration/GetSensorInteractiveMarker.h>
#include <atom_rviz_calibration/OptimizationProgress.h>
#include <atom_rviz_calibration/SaveCollection.h>
#include <atom_rviz_calibration/SetSensorInteractiveMarker.h>

#include "atom_rviz_calibration/calibration_panel.h"
#include "atom_rviz_calibration/calibration_tab.h"
#include "atom_rviz_calibration/collect_data_tab.h"
#include "atom_rviz_calibration/config_tool_client.h"
#include "atom_rviz_calibration/configuration_tab.h"
#include "atom_rviz_calibration/initial_estimate_tab.h"
#include "atom_rviz_calibration/progress_charts.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;
using visualization_msgs::InteractiveMarkerFeedback;
using visualization_msgs::InteractiveMarkerUpdate;

namespace
{
std::string g_fake_config_tool, g_fake_calibrate, g_demo_config, g_results_dir;

ConfigSummary demoSummary()
{
  ConfigSummary s;
  s.path = "/tmp/fake/config.yml";
  s.anchored_sensor = "world_camera";
  s.sensors = { { "hand_camera", "rgb", "hand_camera_optical_frame", "ee_link", "hand_camera_link" },
                { "world_camera", "rgb", "world_camera_optical_frame", "tripod_right_support", "world_camera_link" },
                { "lidar3d", "lidar3d", "lidar3d", "tripod_left_support", "lidar3d_base_link" },
                { "lidar2d", "lidar2d", "lidar2d", "base_link", "lidar2d_link" } };
  s.patterns = QStringList{ "pattern_1" };
  return s;
}

template <class T>
T* child(QWidget* w, const char* name)
{
  T* c = w->findChild<T*>(name);
  EXPECT_NE(c, nullptr) << "no widget " << name;
  return c;
}

QString statusOf(QWidget* tab)
{
  return tab->findChild<QLabel*>("statusLabel")->text();
}

// ------------------------------------------------------------------ fake set_initial_estimate
class FakeInitialEstimate
{
public:
  explicit FakeInitialEstimate(const std::vector<std::string>& sensors)
  {
    ros::NodeHandle nh;
    update_pub_ = nh.advertise<InteractiveMarkerUpdate>("/set_initial_estimate/update", 10);
    for (const std::string& s : sensors)
    {
      servers_.push_back(nh.advertiseService<GetSensorInteractiveMarker::Request, GetSensorInteractiveMarker::Response>(
          "/set_initial_estimate/" + s + "/get_sensor_interactive_marker",
          [s](GetSensorInteractiveMarker::Request&, GetSensorInteractiveMarker::Response& res) {
            res.visible = s != "lidar3d";
            res.scale = s == "lidar3d" ? 2.0f : 0.5f;
            return true;
          }));
      servers_.push_back(nh.advertiseService<SetSensorInteractiveMarker::Request, SetSensorInteractiveMarker::Response>(
          "/set_initial_estimate/" + s + "/set_sensor_interactive_marker",
          [this, s](SetSensorInteractiveMarker::Request& req, SetSensorInteractiveMarker::Response& res) {
            std::lock_guard<std::mutex> lock(mutex_);
            set_calls_.push_back({ s, req });
            res.success = true;
            res.message = "ok";
            return true;
          }));
    }
  }
  void publishPose(const std::string& name, const std::string& frame, double x, double y, double z, double yaw)
  {
    InteractiveMarkerUpdate u;
    u.server_id = "/set_initial_estimate";
    u.type = InteractiveMarkerUpdate::UPDATE;
    visualization_msgs::InteractiveMarkerPose p;
    p.name = name;
    p.header.frame_id = frame;
    p.pose.position.x = x;
    p.pose.position.y = y;
    p.pose.position.z = z;
    p.pose.orientation.z = std::sin(yaw / 2);
    p.pose.orientation.w = std::cos(yaw / 2);
    u.poses.push_back(p);
    update_pub_.publish(u);
  }
  bool connected() const { return update_pub_.getNumSubscribers() > 0; }
  std::vector<std::pair<std::string, SetSensorInteractiveMarker::Request>> setCalls()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return set_calls_;
  }

private:
  ros::Publisher update_pub_;
  std::vector<ros::ServiceServer> servers_;
  std::mutex mutex_;
  std::vector<std::pair<std::string, SetSensorInteractiveMarker::Request>> set_calls_;
};

// ------------------------------------------------------------------ fake collect_data
std::string datasetJson(int collections, bool realistic)
{
  std::string out = R"({"_metadata": {"version": "3.0", "dataset_file": "/data/fake/dataset.json"}, "collections": {)";
  for (int c = 0; c < collections; ++c)
  {
    char name[16];
    std::snprintf(name, sizeof(name), "%03d", c);
    out += std::string(c ? "," : "") + "\"" + name + "\": {\"labels\": {\"pattern_1\": {";
    out += "\"hand_camera\": {\"detected\": true, \"idxs\": [";
    const int corners = realistic ? 80 : 2;
    for (int i = 0; i < corners; ++i)
      out += std::string(i ? "," : "") + "{\"id\": " + std::to_string(i) + ", \"x\": 312.25, \"y\": 201.5}";
    out += "]}, \"lidar3d\": {\"detected\": " + std::string(c % 3 ? "true" : "false") + ", \"idxs\": [";
    const int points = c % 3 ? (realistic ? 700 : 5) : 0;
    for (int i = 0; i < points; ++i)
      out += std::string(i ? "," : "") + std::to_string(1000 + i);
    out += "], \"idxs_limit_points\": []}}}";
    if (realistic)
    {
      out += ", \"transforms\": {";
      for (int t = 0; t < 35; ++t)
        out += std::string(t ? "," : "") + "\"a" + std::to_string(t) +
               "-b\": {\"trans\": [0.1, 0.2, 0.3], \"quat\": [0, 0, 0, 1], \"parent\": \"a\", \"child\": \"b\"}";
      out += "}";
    }
    out += "}";
  }
  return out + "}}";
}

class FakeCollectData
{
public:
  FakeCollectData(int collections, bool realistic) : collections_(collections), realistic_(realistic)
  {
    ros::NodeHandle nh;
    marker_pub_ = nh.advertise<InteractiveMarkerUpdate>("/data_labeler/update", 10);
    servers_.push_back(nh.advertiseService<SaveCollection::Request, SaveCollection::Response>(
        "/collect_data/save_collection", [this](SaveCollection::Request&, SaveCollection::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++save_calls_;
          res.success = save_succeeds_;
          res.message = save_succeeds_ ? "Saved collection " + std::to_string(collections_) :
                                         "Not saved: lidar3d has no message within 0.5 s of hand_camera";
          if (save_succeeds_)
          {
            ++collections_;
            json_.clear();
          }
          return true;
        }));
    servers_.push_back(nh.advertiseService<DeleteCollection::Request, DeleteCollection::Response>(
        "/collect_data/delete_collection", [this](DeleteCollection::Request& req, DeleteCollection::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          deleted_.push_back(req.collection_name);
          res.success = true;
          res.message = "Deleted collection " + req.collection_name;
          return true;
        }));
    servers_.push_back(nh.advertiseService<GetDataset::Request, GetDataset::Response>(
        "/collect_data/get_dataset", [this](GetDataset::Request&, GetDataset::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++get_calls_;
          if (json_.empty())
            json_ = datasetJson(collections_, realistic_);
          res.success = true;
          res.dataset_json = json_;
          return true;
        }));
  }
  void setSaveSucceeds(bool ok)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    save_succeeds_ = ok;
  }
  int saveCalls()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return save_calls_;
  }
  int getCalls()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return get_calls_;
  }
  std::vector<std::string> deleted()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return deleted_;
  }
  size_t datasetBytes()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return datasetJson(collections_, realistic_).size();
  }
  void publishSeed(const std::string& name, const std::string& frame, double x, double y, double z)
  {
    InteractiveMarkerUpdate u;
    u.type = InteractiveMarkerUpdate::UPDATE;
    visualization_msgs::InteractiveMarkerPose p;
    p.name = name;
    p.header.frame_id = frame;
    p.pose.position.x = x;
    p.pose.position.y = y;
    p.pose.position.z = z;
    p.pose.orientation.w = 1;
    u.poses.push_back(p);
    marker_pub_.publish(u);
  }
  bool markerConnected() const { return marker_pub_.getNumSubscribers() > 0; }

private:
  int collections_;
  bool realistic_;
  ros::Publisher marker_pub_;
  std::vector<ros::ServiceServer> servers_;
  std::mutex mutex_;
  bool save_succeeds_ = true;
  int save_calls_ = 0, get_calls_ = 0;
  std::vector<std::string> deleted_;
  std::string json_;
};

}  // namespace

// ================================================================== Initial Estimate

TEST(InitialEstimateTab, WithoutBackEndButtonsAreDisabledAndStatusNamesTheNode)
{
  InitialEstimateTab tab;
  tab.initializeRos();
  tab.setConfig(demoSummary());
  ASSERT_TRUE(waitFor([&]() { return tab.backend()->known(); }));
  EXPECT_FALSE(tab.backend()->available());
  EXPECT_FALSE(child<QPushButton>(&tab, "savePoseButton")->isEnabled());
  EXPECT_FALSE(child<QPushButton>(&tab, "resetAllButton")->isEnabled());
  EXPECT_FALSE(child<QCheckBox>(&tab, "show_hand_camera")->isEnabled());
  const QString status = statusOf(&tab);
  EXPECT_TRUE(status.contains("set_initial_estimate is not running")) << status.toStdString();
  EXPECT_TRUE(status.contains("roslaunch atom_rviz_calibration set_initial_estimate.launch")) << status.toStdString();
}

TEST(InitialEstimateTab, NudgesFollowTheMarkerAndMenuButtonsPublishMenuSelect)
{
  FakeInitialEstimate fake({ "hand_camera", "lidar3d", "lidar2d" });
  Recorder<InteractiveMarkerFeedback> feedback("/set_initial_estimate/feedback");
  InitialEstimateTab tab;
  tab.initializeRos();
  tab.setConfig(demoSummary());
  ASSERT_TRUE(waitFor([&]() { return tab.backend()->available(); }));
  ASSERT_TRUE(waitFor([&]() { return fake.connected() && feedback.connected(); }));

  // Get service results populate the table (lidar3d: hidden, scale 2).
  ASSERT_TRUE(waitFor([&]() { return !child<QCheckBox>(&tab, "show_lidar3d")->isChecked(); }));
  EXPECT_DOUBLE_EQ(child<QDoubleSpinBox>(&tab, "scale_lidar3d")->value(), 2.0);

  // The anchored sensor is greyed out and has no editable marker settings.
  auto* table = child<QTableWidget>(&tab, "sensorsTable");
  EXPECT_FALSE(table->item(1, 0)->flags() & Qt::ItemIsEnabled);
  EXPECT_FALSE(child<QCheckBox>(&tab, "show_world_camera")->isEnabled());

  tab.selectSensor("hand_camera");
  EXPECT_TRUE(child<QLabel>(&tab, "selectedSensorLabel")->text().contains("hand_camera"));
  auto* pose_group = child<QWidget>(&tab, "poseGroup");
  EXPECT_FALSE(pose_group->isEnabled()) << "no pose known yet: nudging would jump the sensor to the origin";

  fake.publishPose("hand_camera", "ee_link", 0.1, 0.2, 0.3, 0.0);
  ASSERT_TRUE(waitFor([&]() { return pose_group->isEnabled(); }));
  EXPECT_NEAR(child<QDoubleSpinBox>(&tab, "zSpin")->value(), 0.3, 1e-9);
  EXPECT_EQ(feedback.count(), 0u) << "following the marker must not publish feedback";

  // Yaw spin box -> POSE_UPDATE with q = Rz(30 deg), same position, frame = parent_link.
  child<QDoubleSpinBox>(&tab, "yawSpin")->setValue(30.0);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == 1; }));
  InteractiveMarkerFeedback fb = feedback.last();
  EXPECT_EQ(fb.event_type, InteractiveMarkerFeedback::POSE_UPDATE);
  EXPECT_EQ(fb.marker_name, "hand_camera");
  EXPECT_EQ(fb.header.frame_id, "ee_link");
  EXPECT_NEAR(fb.pose.position.x, 0.1, 1e-9);
  EXPECT_NEAR(fb.pose.position.y, 0.2, 1e-9);
  EXPECT_NEAR(fb.pose.position.z, 0.3, 1e-9);
  EXPECT_NEAR(fb.pose.orientation.x, 0.0, 1e-9);
  EXPECT_NEAR(fb.pose.orientation.y, 0.0, 1e-9);
  EXPECT_NEAR(fb.pose.orientation.z, std::sin(M_PI / 12), 1e-9);
  EXPECT_NEAR(fb.pose.orientation.w, std::cos(M_PI / 12), 1e-9);

  // Roll then pitch on top: the quaternion is Rz(yaw) Ry(pitch) Rx(roll).
  child<QDoubleSpinBox>(&tab, "rollSpin")->setValue(10.0);
  child<QDoubleSpinBox>(&tab, "pitchSpin")->setValue(20.0);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == 3; }));
  fb = feedback.last();
  const double r = 10 * M_PI / 180 / 2, p = 20 * M_PI / 180 / 2, y = 30 * M_PI / 180 / 2;
  EXPECT_NEAR(fb.pose.orientation.x, std::sin(r) * std::cos(p) * std::cos(y) - std::cos(r) * std::sin(p) * std::sin(y), 1e-9);
  EXPECT_NEAR(fb.pose.orientation.y, std::cos(r) * std::sin(p) * std::cos(y) + std::sin(r) * std::cos(p) * std::sin(y), 1e-9);
  EXPECT_NEAR(fb.pose.orientation.z, std::cos(r) * std::cos(p) * std::sin(y) - std::sin(r) * std::sin(p) * std::cos(y), 1e-9);
  EXPECT_NEAR(fb.pose.orientation.w, std::cos(r) * std::cos(p) * std::cos(y) + std::sin(r) * std::sin(p) * std::sin(y), 1e-9);

  // x slider: 1 mm per step.
  child<QSlider>(&tab, "xSlider")->setValue(150);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == 4; }));
  EXPECT_NEAR(feedback.last().pose.position.x, 0.150, 1e-9);

  // Dragged in the 3D view: the widgets follow, nothing is re-published.
  pump(350);  // past the echo window
  const size_t before = feedback.count();
  fake.publishPose("hand_camera", "ee_link", 0.5, 0.2, 0.3, 45 * M_PI / 180);
  ASSERT_TRUE(waitFor([&]() { return std::abs(child<QDoubleSpinBox>(&tab, "yawSpin")->value() - 45.0) < 1e-6; }));
  EXPECT_NEAR(child<QDoubleSpinBox>(&tab, "xSpin")->value(), 0.5, 1e-9);
  EXPECT_EQ(child<QSlider>(&tab, "xSlider")->value(), 500);
  EXPECT_NEAR(child<QDoubleSpinBox>(&tab, "rollSpin")->value(), 0.0, 1e-6);
  pump(100);
  EXPECT_EQ(feedback.count(), before) << "following the marker must not publish feedback";

  // Buttons: MENU_SELECT on "menu" 1 / 2 and on "<sensor>_menu" 1.
  QTest::mouseClick(child<QPushButton>(&tab, "savePoseButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == before + 1; }));
  EXPECT_EQ(feedback.last().event_type, InteractiveMarkerFeedback::MENU_SELECT);
  EXPECT_EQ(feedback.last().marker_name, "menu");
  EXPECT_EQ(feedback.last().menu_entry_id, 1u);
  // The node's answer on its latched status topic reaches the tab's status line.
  ros::NodeHandle status_nh;
  ros::Publisher status_pub = status_nh.advertise<std_msgs::String>("/set_initial_estimate/status", 1, true);
  std_msgs::String answer;
  answer.data = "saved the initial estimate to /tmp/fake_initial_estimate.urdf";
  status_pub.publish(answer);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("/tmp/fake_initial_estimate.urdf"); }))
      << "status line: " << statusOf(&tab).toStdString();
  QTest::mouseClick(child<QPushButton>(&tab, "resetAllButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == before + 2; }));
  EXPECT_EQ(feedback.last().marker_name, "menu");
  EXPECT_EQ(feedback.last().menu_entry_id, 2u);
  QTest::mouseClick(child<QPushButton>(&tab, "resetPoseButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == before + 3; }));
  EXPECT_EQ(feedback.last().event_type, InteractiveMarkerFeedback::MENU_SELECT);
  EXPECT_EQ(feedback.last().marker_name, "hand_camera_menu");
  EXPECT_EQ(feedback.last().menu_entry_id, 1u);

  // Show/Hide and Scale call the set service with both values.
  child<QCheckBox>(&tab, "show_lidar2d")->setChecked(false);
  ASSERT_TRUE(waitFor([&]() { return !fake.setCalls().empty(); }));
  EXPECT_EQ(fake.setCalls().back().first, "lidar2d");
  EXPECT_FALSE(fake.setCalls().back().second.visible);
  EXPECT_FLOAT_EQ(fake.setCalls().back().second.scale, 0.5f);
  child<QDoubleSpinBox>(&tab, "scale_lidar2d")->setValue(1.25);
  ASSERT_TRUE(waitFor([&]() { return fake.setCalls().size() == 2; }));
  EXPECT_FLOAT_EQ(fake.setCalls().back().second.scale, 1.25f);
  EXPECT_FALSE(fake.setCalls().back().second.visible);
}

TEST(InitialEstimateTab, MarkerPoseAnnouncedBeforeTheConfigIsKept)
{
  // The server's latched update_full reaches the tab before the config has loaded (the panel
  // subscribes at start-up): the pose must still be known once the sensors table exists.
  FakeInitialEstimate fake({ "lidar2d" });
  InitialEstimateTab tab;
  tab.initializeRos();
  ASSERT_TRUE(waitFor([&]() { return fake.connected(); }));
  fake.publishPose("lidar2d", "base_link", 0.32, 0.0, 0.4, 0.0);
  pump(300);
  tab.setConfig(demoSummary());
  tab.selectSensor("lidar2d");
  EXPECT_TRUE(child<QWidget>(&tab, "poseGroup")->isEnabled());
  EXPECT_NEAR(child<QDoubleSpinBox>(&tab, "xSpin")->value(), 0.32, 1e-9);
  EXPECT_NEAR(child<QDoubleSpinBox>(&tab, "zSpin")->value(), 0.4, 1e-9);
}

// ================================================================== Collect Data

TEST(CollectDataTab, WithoutBackEndButtonsAreDisabledAndStatusNamesTheNode)
{
  CollectDataTab tab;
  tab.initializeRos();
  ASSERT_TRUE(waitFor([&]() { return tab.backend()->known(); }));
  EXPECT_FALSE(child<QPushButton>(&tab, "saveButton")->isEnabled());
  EXPECT_FALSE(child<QPushButton>(&tab, "deleteButton")->isEnabled());
  const QString status = statusOf(&tab);
  EXPECT_TRUE(status.contains("collect_data is not running")) << status.toStdString();
  EXPECT_TRUE(status.contains("roslaunch atom_rviz_calibration collect_data.launch")) << status.toStdString();
}

TEST(CollectDataTab, TreeSaveFailureAndDeleteWithConfirmation)
{
  FakeCollectData fake(3, false);
  CollectDataTab tab;
  QSignalSpy dataset_spy(&tab, &CollectDataTab::datasetChanged);
  tab.initializeRos();
  tab.setConfig(demoSummary());
  auto* tree = child<QTreeWidget>(&tab, "collectionsTree");
  ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 3; }));  // refreshed on connect
  EXPECT_EQ(child<QLabel>(&tab, "countLabel")->text(), "Collections: 3");
  QTreeWidgetItem* c1 = tree->topLevelItem(1);
  EXPECT_EQ(c1->data(0, Qt::UserRole).toString(), "001");
  ASSERT_EQ(c1->childCount(), 2);
  EXPECT_EQ(c1->child(0)->text(0), "hand_camera");
  EXPECT_EQ(c1->child(0)->text(2), "2");
  EXPECT_TRUE(c1->child(1)->text(1).contains("yes"));
  EXPECT_EQ(c1->child(1)->text(2), "5");
  EXPECT_TRUE(tree->topLevelItem(0)->child(1)->text(1).contains("no"));
  ASSERT_GE(dataset_spy.count(), 1);
  EXPECT_EQ(dataset_spy.last().at(1).toString(), "/data/fake/dataset.json");

  // Save fails: the node's message is shown, and the tree is refreshed anyway.
  fake.setSaveSucceeds(false);
  const int gets = fake.getCalls();
  QTest::mouseClick(child<QPushButton>(&tab, "saveButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("failed"); }));
  EXPECT_TRUE(statusOf(&tab).contains("lidar3d has no message within 0.5 s")) << statusOf(&tab).toStdString();
  ASSERT_TRUE(waitFor([&]() { return fake.getCalls() > gets; }));

  // Save succeeds: one more collection in the tree. (Buttons are disabled while a call is in
  // flight, so a double click cannot save twice.)
  fake.setSaveSucceeds(true);
  ASSERT_TRUE(waitFor([&]() { return child<QPushButton>(&tab, "saveButton")->isEnabled(); }));
  QTest::mouseClick(child<QPushButton>(&tab, "saveButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 4; }));
  EXPECT_TRUE(statusOf(&tab).contains("Saved collection 3")) << statusOf(&tab).toStdString();

  // Delete with nothing selected: a warning, and no call.
  tree->clearSelection();
  ASSERT_TRUE(tab.selectedCollection().isEmpty());
  ASSERT_TRUE(waitFor([&]() { return child<QPushButton>(&tab, "deleteButton")->isEnabled(); }));
  auto warning = answerNextMessageBox(QMessageBox::Ok);
  QTest::mouseClick(child<QPushButton>(&tab, "deleteButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return warning->seen; }));
  EXPECT_TRUE(warning->text.contains("No collection is selected")) << warning->text.toStdString();
  pump(200);
  EXPECT_TRUE(fake.deleted().empty());

  // Select a sensor row of collection 001: the collection is selected. Answer "No": no call.
  tree->topLevelItem(1)->setExpanded(true);
  tree->setCurrentItem(tree->topLevelItem(1)->child(0));
  EXPECT_EQ(tab.selectedCollection(), "001");
  EXPECT_TRUE(child<QLabel>(&tab, "selectedCollectionLabel")->text().contains("001"));
  auto no = answerNextMessageBox(QMessageBox::No);
  QTest::mouseClick(child<QPushButton>(&tab, "deleteButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return no->seen; }));
  EXPECT_TRUE(no->text.contains("Are you sure you want to delete collection 001?")) << no->text.toStdString();
  pump(200);
  EXPECT_TRUE(fake.deleted().empty());

  // Answer "Yes": delete_collection("001"), then a refresh.
  ASSERT_TRUE(waitFor([&]() { return child<QPushButton>(&tab, "deleteButton")->isEnabled(); }));
  const int gets_before_delete = fake.getCalls();
  auto yes = answerNextMessageBox(QMessageBox::Yes);
  QTest::mouseClick(child<QPushButton>(&tab, "deleteButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !fake.deleted().empty(); }));
  EXPECT_EQ(fake.deleted(), std::vector<std::string>{ "001" });
  ASSERT_TRUE(waitFor([&]() { return fake.getCalls() > gets_before_delete; }));
}

TEST(CollectDataTab, LidarSeedFollowsMarkerAndPublishesPoseUpdate)
{
  FakeCollectData fake(0, false);
  Recorder<InteractiveMarkerFeedback> feedback("/data_labeler/feedback");
  CollectDataTab tab;
  tab.initializeRos();
  tab.setConfig(demoSummary());
  auto* combo = child<QComboBox>(&tab, "seedSensorCombo");
  ASSERT_EQ(combo->count(), 2);  // lidar3d and lidar2d only
  EXPECT_EQ(combo->currentData().toString(), "lidar3d");
  ASSERT_TRUE(waitFor([&]() { return tab.backend()->available() && fake.markerConnected() && feedback.connected(); }));
  auto* x = child<QDoubleSpinBox>(&tab, "seedXSpin");
  EXPECT_FALSE(x->isEnabled()) << "seed position unknown until data_labeler announces it";

  fake.publishSeed("lidar3d", "lidar3d", 0.94, 1.26, -0.10);
  ASSERT_TRUE(waitFor([&]() { return x->isEnabled(); }));
  EXPECT_NEAR(x->value(), 0.94, 1e-9);
  EXPECT_NEAR(child<QDoubleSpinBox>(&tab, "seedZSpin")->value(), -0.10, 1e-9);
  pump(50);
  EXPECT_EQ(feedback.count(), 0u);

  child<QDoubleSpinBox>(&tab, "seedYSpin")->setValue(1.5);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == 1; }));
  const InteractiveMarkerFeedback fb = feedback.last();
  EXPECT_EQ(fb.event_type, InteractiveMarkerFeedback::POSE_UPDATE);
  EXPECT_EQ(fb.marker_name, "lidar3d");
  EXPECT_EQ(fb.header.frame_id, "lidar3d");
  EXPECT_NEAR(fb.pose.position.x, 0.94, 1e-9);
  EXPECT_NEAR(fb.pose.position.y, 1.5, 1e-9);
  EXPECT_NEAR(fb.pose.position.z, -0.10, 1e-9);
  EXPECT_NEAR(fb.pose.orientation.w, 1.0, 1e-9);
}

// GUI-thread stall during Save Collection: printed as a table (and written to the results
// folder); the only assertion is a generous bound.
TEST(CollectDataTab, GuiThreadStallDuringSaveCollection)
{
  struct Row
  {
    std::string scenario;
    qint64 max_gap_ms;
    qint64 round_trip_ms;
    std::string outcome;
  };
  std::vector<Row> rows;
  {
    CollectDataTab tab;
    tab.initializeRos();
    ASSERT_TRUE(waitFor([&]() { return tab.backend()->known(); }));
    Heartbeat hb;
    QElapsedTimer clock;
    hb.start();
    clock.start();
    // The button is disabled (node absent); the slot is what a click just before the poll noticed would run.
    ASSERT_TRUE(QMetaObject::invokeMethod(&tab, "onSaveClicked"));
    ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("failed"); }, 5000));
    rows.push_back({ "back end absent", hb.stop(), clock.elapsed(), statusOf(&tab).toStdString() });
  }
  for (bool realistic : { false, true })
  {
    FakeCollectData fake(100, realistic);
    CollectDataTab tab;
    tab.initializeRos();
    auto* tree = tab.findChild<QTreeWidget*>("collectionsTree");
    ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 100; }, 8000));
    const size_t bytes = fake.datasetBytes();
    Heartbeat hb;
    QElapsedTimer clock;
    hb.start();
    clock.start();
    QTest::mouseClick(tab.findChild<QPushButton*>("saveButton"), Qt::LeftButton);
    ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 101; }, 8000));
    rows.push_back({ std::string("fake collect_data, 100 collections, ") + (realistic ? "realistic" : "small") +
                         " labels (" + std::to_string(bytes / 1024) + " KiB json)",
                     hb.stop(), clock.elapsed(), "tree shows 101 collections" });
  }
  std::string table = "\nGUI-thread stall during Save Collection (5 ms heartbeat)\n";
  char line[512];
  std::snprintf(line, sizeof(line), "%-68s %12s %15s  %s\n", "scenario", "max gap ms", "round trip ms", "outcome");
  table += line;
  for (const Row& r : rows)
  {
    std::snprintf(line, sizeof(line), "%-68s %12lld %15lld  %s\n", r.scenario.c_str(), static_cast<long long>(r.max_gap_ms),
                  static_cast<long long>(r.round_trip_ms), r.outcome.substr(0, 80).c_str());
    table += line;
  }
  std::printf("%s", table.c_str());
  std::fflush(stdout);
  if (!g_results_dir.empty())
  {
    QDir().mkpath(QString::fromStdString(g_results_dir));
    std::ofstream(g_results_dir + "/panel_stall.txt") << table;
  }
  for (const Row& r : rows)
    EXPECT_LT(r.max_gap_ms, 250) << r.scenario;
}

// ================================================================== Configuration

class ConfigurationTabTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(dir_.isValid());
    QDir().mkpath(dir_.filePath("fake_calibration/calibration"));
    config_path_ = dir_.filePath("fake_calibration/calibration/config.yml");
    qputenv("FAKE_CONFIG_PATH", config_path_.toUtf8());
    tab_.configTool()->setCommand(QString::fromStdString(g_fake_config_tool), {});
  }
  bool idle()
  {
    return !tab_.configTool()->busy();
  }
  QTemporaryDir dir_;
  QString config_path_;
  ConfigurationTab tab_;
};

TEST_F(ConfigurationTabTest, LoadByPackageFillsTheFieldsAndTellsTheOtherTabs)
{
  QSignalSpy spy(&tab_, &ConfigurationTab::configLoaded);
  child<QLineEdit>(&tab_, "packageEdit")->setText("fake_calibration");
  QTest::mouseClick(child<QPushButton>(&tab_, "loadButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return spy.count() == 1; }, 8000)) << statusOf(&tab_).toStdString();
  const auto summary = spy.last().at(0).value<ConfigSummary>();
  EXPECT_EQ(summary.path, config_path_);
  EXPECT_EQ(summary.anchored_sensor, "world_camera");
  ASSERT_EQ(summary.sensors.size(), 4);
  EXPECT_EQ(summary.patterns, QStringList{ "pattern_1" });
  bool found = false;
  for (const SensorInfo& s : summary.sensors)
    if (s.name == "lidar3d")
    {
      found = true;
      EXPECT_EQ(s.modality, "lidar3d");
      EXPECT_EQ(s.parent_link, "tripod_left_support");
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(child<QLineEdit>(&tab_, "worldLinkEdit")->text(), "world");
  EXPECT_EQ(child<QLineEdit>(&tab_, "maxDurationEdit")->text(), "0.5");
  EXPECT_EQ(child<QLineEdit>(&tab_, "dimensionXEdit")->text(), "11");
  EXPECT_EQ(child<QComboBox>(&tab_, "fixedCombo")->currentText(), "false");
  child<QComboBox>(&tab_, "sensorCombo")->setCurrentText("lidar3d");
  EXPECT_EQ(child<QLineEdit>(&tab_, "topicNameEdit")->text(), "/lidar3d/points");
  EXPECT_EQ(child<QComboBox>(&tab_, "modalityCombo")->currentText(), "lidar3d");
  EXPECT_TRUE(child<QListWidget>(&tab_, "problemsList")->isHidden());
}

TEST_F(ConfigurationTabTest, MissingPackageAndMissingFileGiveClearMessages)
{
  child<QLineEdit>(&tab_, "packageEdit")->setText("nope_calibration");
  QTest::mouseClick(child<QPushButton>(&tab_, "loadButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab_).contains("not found"); }, 8000)) << statusOf(&tab_).toStdString();
  EXPECT_TRUE(statusOf(&tab_).contains("ROS package 'nope_calibration' not found"));
  ASSERT_TRUE(waitFor([&]() { return idle(); }));
  tab_.loadPath(dir_.filePath("missing.yml"));
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab_).contains("does not exist"); }, 8000)) << statusOf(&tab_).toStdString();
  EXPECT_FALSE(child<QPushButton>(&tab_, "updateButton")->isEnabled());
}

TEST_F(ConfigurationTabTest, ProblemsFromTheCoreMarkTheirField)
{
  tab_.loadPath(dir_.filePath("invalid.yml"));
  ASSERT_TRUE(waitFor([&]() { return !tab_.configPath().isEmpty() && idle(); }, 8000)) << statusOf(&tab_).toStdString();
  auto* list = child<QListWidget>(&tab_, "problemsList");
  EXPECT_FALSE(list->isHidden());
  ASSERT_EQ(list->count(), 1);
  EXPECT_TRUE(list->item(0)->text().contains("calibration_patterns.pattern_1.size"));
  auto* size = child<QLineEdit>(&tab_, "sizeEdit");
  EXPECT_TRUE(size->property("invalid").toBool());
  EXPECT_TRUE(size->toolTip().contains("positive number of metres")) << size->toolTip().toStdString();
  EXPECT_FALSE(size->styleSheet().isEmpty());
  EXPECT_FALSE(child<QLineEdit>(&tab_, "innerSizeEdit")->property("invalid").toBool());
  EXPECT_FALSE(child<QLineEdit>(&tab_, "worldLinkEdit")->property("invalid").toBool());
  // Clicking the problem brings its sub-tab forward.
  auto* sub = child<QTabWidget>(&tab_, "subTabs");
  sub->setCurrentIndex(0);
  list->setCurrentRow(0);
  Q_EMIT list->itemClicked(list->item(0));
  EXPECT_EQ(sub->currentWidget()->objectName(), "patternPage");
}

TEST_F(ConfigurationTabTest, InvalidEditIsMarkedAndNothingIsWritten)
{
  tab_.loadPath(config_path_);
  ASSERT_TRUE(waitFor([&]() { return !tab_.configPath().isEmpty() && idle(); }, 8000));
  auto* size = child<QLineEdit>(&tab_, "sizeEdit");
  size->clear();
  QTest::keyClicks(size, "-0.06");
  EXPECT_EQ(tab_.pendingChanges().value("calibration_patterns.pattern_1.size").toDouble(), -0.06);
  QTest::mouseClick(child<QPushButton>(&tab_, "updateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab_).contains("Not saved"); }, 8000)) << statusOf(&tab_).toStdString();
  EXPECT_TRUE(size->property("invalid").toBool());
  EXPECT_FALSE(QFile::exists(config_path_ + ".saved.json"));
}

TEST_F(ConfigurationTabTest, ValidEditsAreSentAsFlatKeys)
{
  tab_.loadPath(config_path_);
  ASSERT_TRUE(waitFor([&]() { return !tab_.configPath().isEmpty() && idle(); }, 8000));
  auto* world = child<QLineEdit>(&tab_, "worldLinkEdit");
  world->clear();
  QTest::keyClicks(world, "base_link");
  child<QComboBox>(&tab_, "sensorCombo")->setCurrentText("hand_camera");
  auto* topic = child<QLineEdit>(&tab_, "topicNameEdit");
  topic->clear();
  QTest::keyClicks(topic, "/x");
  auto* dim = child<QLineEdit>(&tab_, "dimensionXEdit");
  dim->clear();
  QTest::keyClicks(dim, "9");
  QTest::mouseClick(child<QPushButton>(&tab_, "updateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return QFile::exists(config_path_ + ".saved.json") && idle(); }, 8000))
      << statusOf(&tab_).toStdString();
  QFile f(config_path_ + ".saved.json");
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QJsonObject sent = QJsonDocument::fromJson(f.readAll()).object();
  EXPECT_EQ(sent.value("world_link").toString(), "base_link");
  EXPECT_EQ(sent.value("sensors.hand_camera.topic_name").toString(), "/x");
  EXPECT_TRUE(sent.value("calibration_patterns.pattern_1.dimension.x").isDouble());
  EXPECT_EQ(sent.value("calibration_patterns.pattern_1.dimension.x").toInt(), 9);
  EXPECT_EQ(sent.size(), 3);
  EXPECT_TRUE(statusOf(&tab_).contains("Saved")) << statusOf(&tab_).toStdString();
}

TEST(ConfigurationTabRealCore, RealConfigToolLoadsTheDemoConfigAndRefusesAnInvalidEdit)
{
  const QString tool = findPackageExecutable("atom_rviz_calibration", "config_tool");
  if (tool.isEmpty() || g_demo_config.empty())
    GTEST_SKIP() << "config_tool not built";
  QTemporaryDir dir;
  const QString copy = dir.filePath("config.yml");
  ASSERT_TRUE(QFile::copy(QString::fromStdString(g_demo_config), copy));
  QFile original(copy);
  ASSERT_TRUE(original.open(QIODevice::ReadOnly));
  const QByteArray before = original.readAll();
  original.close();

  ConfigurationTab tab;
  tab.configTool()->setCommand(tool, {});
  QSignalSpy spy(&tab, &ConfigurationTab::configLoaded);
  tab.loadPath(copy);
  ASSERT_TRUE(waitFor([&]() { return spy.count() == 1; }, 15000)) << statusOf(&tab).toStdString();
  EXPECT_GE(spy.last().at(0).value<ConfigSummary>().sensors.size(), 1);

  auto* size = child<QLineEdit>(&tab, "sizeEdit");
  size->clear();
  QTest::keyClicks(size, "-1");
  QTest::mouseClick(child<QPushButton>(&tab, "updateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("Not saved"); }, 15000)) << statusOf(&tab).toStdString();
  EXPECT_TRUE(size->property("invalid").toBool()) << size->toolTip().toStdString();
  ASSERT_TRUE(original.open(QIODevice::ReadOnly));
  EXPECT_EQ(original.readAll(), before) << "an invalid edit must leave the file untouched";
}

// ================================================================== Calibration

TEST(CalibrationTab, CommandLineBuildsFromTheTable)
{
  CalibrationTab tab;
  tab.setConfig(demoSummary());
  child<QLineEdit>(&tab, "jsonEdit")->setText("/data/fake/dataset.json");
  auto* table = child<QTableWidget>(&tab, "argsTable");
  for (int r = 0; r < table->rowCount(); ++r)
    if (table->item(r, 0)->data(Qt::UserRole).toString() == "-v")
      table->item(r, 0)->setCheckState(Qt::Checked);
  child<QSpinBox>(&tab, "srSpin")->setValue(4);  // editing a value ticks its argument
  child<QSpinBox>(&tab, "csfMaxSpin")->setValue(5);
  child<QSpinBox>(&tab, "csfMinSpin")->setValue(2);
  for (QAction* a : child<QToolButton>(&tab, "ssfButton")->menu()->actions())
    if (a->text() == "world_camera" || a->text() == "lidar2d")
      a->setChecked(false);
  const QStringList args = tab.arguments();
  const QStringList expected{ "-json", "/data/fake/dataset.json", "-v", "-sr", "4", "-ssf", "hand_camera,lidar3d",
                              "-csf", "2-5", "-rf", tab.resultsFile() };
  EXPECT_EQ(args, expected) << args.join(' ').toStdString();
  const QString shown = child<QPlainTextEdit>(&tab, "commandEdit")->toPlainText();
  EXPECT_TRUE(shown.startsWith("rosrun atom_rviz_calibration calibrate -json /data/fake/dataset.json -v -sr 4"))
      << shown.toStdString();
  EXPECT_TRUE(shown.contains("-ssf \"hand_camera,lidar3d\" -csf \"2-5\"")) << shown.toStdString();
  // Help lists one line per argument.
  auto box = answerNextMessageBox(QMessageBox::Ok);
  QTest::mouseClick(child<QPushButton>(&tab, "helpButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return box->seen; }));
  EXPECT_EQ(box->text.count("<tr>"), calibrateFlagHelp().size());
}

TEST(CalibrationTab, DatasetFromCollectDataPrefillsJsonAndRange)
{
  CalibrationTab tab;
  tab.setDataset({ "000", "001", "007" }, "/data/fake/dataset.json");
  EXPECT_EQ(child<QLineEdit>(&tab, "jsonEdit")->text(), "/data/fake/dataset.json");
  EXPECT_EQ(child<QSpinBox>(&tab, "csfMinSpin")->value(), 0);
  EXPECT_EQ(child<QSpinBox>(&tab, "csfMaxSpin")->value(), 7);
  EXPECT_FALSE(tab.arguments().contains("-csf")) << "pre-filling the range does not enable it";
  // A path the user typed is not overwritten.
  child<QLineEdit>(&tab, "jsonEdit")->setText("/mine.json");
  tab.setDataset({ "000" }, "/data/other/dataset.json");
  EXPECT_EQ(child<QLineEdit>(&tab, "jsonEdit")->text(), "/mine.json");
}

TEST(CalibrationTab, RunPlotsProgressAndShowsResults)
{
  ros::NodeHandle nh;
  ros::Publisher progress = nh.advertise<OptimizationProgress>("/calibrate/progress", 10, true);
  CalibrationTab tab;
  tab.initializeRos();
  tab.setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
  child<QLineEdit>(&tab, "jsonEdit")->setText("/data/fake/dataset.json");
  ASSERT_TRUE(waitFor([&]() { return progress.getNumSubscribers() > 0; }));

  for (uint32_t i = 0; i < 4; ++i)
  {
    OptimizationProgress m;
    m.iteration = i;
    m.total_error = 1000.0 / (1 + i * i);
    m.sensor_names = { "hand_camera", "lidar3d" };
    m.sensor_rms = { 5.0 / (1 + i), 0.05 / (1 + i) };
    m.sensor_units = { "px", "m" };
    m.status = i == 0 ? "starting" : "running";
    progress.publish(m);
    ros::WallDuration(0.02).sleep();
  }
  ASSERT_TRUE(waitFor([&]() { return tab.charts()->pointCount() == 4; })) << tab.charts()->pointCount();
  EXPECT_EQ(tab.charts()->sensorSeriesCount(), 2);

  QTest::mouseClick(child<QPushButton>(&tab, "calibrateButton"), Qt::LeftButton);
  EXPECT_TRUE(tab.running());
  EXPECT_FALSE(child<QPushButton>(&tab, "calibrateButton")->isEnabled());
  EXPECT_TRUE(child<QPushButton>(&tab, "stopButton")->isEnabled());
  ASSERT_TRUE(waitFor([&]() { return !tab.running(); }, 10000));
  EXPECT_TRUE(child<QLabel>(&tab, "runStatusLabel")->text().contains("finished"))
      << child<QLabel>(&tab, "runStatusLabel")->text().toStdString();
  EXPECT_TRUE(child<QPlainTextEdit>(&tab, "outputEdit")->toPlainText().contains("fake calibrate args: -json"));
  auto* results = child<QTableWidget>(&tab, "resultsTable");
  ASSERT_EQ(results->rowCount(), 2);
  EXPECT_EQ(results->item(0, 0)->text(), "hand_camera (rgb)");
  EXPECT_EQ(results->item(0, 1)->text(), "0.412 px");
  EXPECT_EQ(results->item(0, 2)->text(), "0.31 / 0.012");
  EXPECT_EQ(results->item(1, 1)->text(), "10.20 mm");
  EXPECT_EQ(results->item(1, 3)->text(), "–");
  EXPECT_TRUE(child<QLabel>(&tab, "resultsSummaryLabel")->text().contains("converged"));
}

TEST(CalibrationTab, StopTerminatesTheRun)
{
  qputenv("FAKE_CALIBRATE_SLEEP", "30");
  CalibrationTab tab;
  tab.setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
  child<QLineEdit>(&tab, "jsonEdit")->setText("/data/fake/dataset.json");
  QTest::mouseClick(child<QPushButton>(&tab, "calibrateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return child<QPlainTextEdit>(&tab, "outputEdit")->toPlainText().contains("fake calibrate args"); }, 8000));
  QElapsedTimer clock;
  clock.start();
  QTest::mouseClick(child<QPushButton>(&tab, "stopButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !tab.running(); }, 6000));
  EXPECT_LT(clock.elapsed(), 5000);
  EXPECT_TRUE(child<QLabel>(&tab, "runStatusLabel")->text().contains("Stopped"));
  EXPECT_EQ(child<QTableWidget>(&tab, "resultsTable")->rowCount(), 0);
  qunsetenv("FAKE_CALIBRATE_SLEEP");
}

// ================================================================== the panel shell

TEST(CalibrationPanel, SavesAndRestoresItsStateInTheRvizConfig)
{
  rviz::Config config;
  {
    CalibrationPanel panel;
    panel.onInitialize();
    QSignalSpy changed(&panel, &rviz::Panel::configChanged);
    panel.setCurrentTab(3);
    EXPECT_GE(changed.count(), 1);
    panel.findChild<QLineEdit*>("packageEdit")->setText("fake_calibration");
    panel.calibrationTab()->findChild<QLineEdit*>("jsonEdit")->setText("/data/fake/dataset.json");
    panel.calibrationTab()->findChild<QSpinBox*>("ssSpin")->setValue(17);
    panel.save(config);
  }
  CalibrationPanel restored;
  restored.onInitialize();
  restored.load(config);
  EXPECT_EQ(restored.currentTab(), 3);
  EXPECT_EQ(restored.findChild<QLineEdit*>("packageEdit")->text(), "fake_calibration");
  const QStringList args = restored.calibrationTab()->arguments();
  EXPECT_EQ(args.mid(0, 4), (QStringList{ "-json", "/data/fake/dataset.json", "-ss", "17" }));
}

int main(int argc, char** argv)
{
  qputenv("QT_QPA_PLATFORM", "offscreen");
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "panel_tabs_test");
  ros::NodeHandle pnh("~");
  pnh.getParam("fake_config_tool", g_fake_config_tool);
  pnh.getParam("fake_calibrate", g_fake_calibrate);
  pnh.getParam("demo_config", g_demo_config);
  if (!pnh.getParam("results_dir", g_results_dir))
  {
    const char* ros_home = std::getenv("ROS_HOME");
    const char* home = std::getenv("HOME");
    g_results_dir = std::string(ros_home ? ros_home : (std::string(home ? home : "/tmp") + "/.ros")) +
                    "/test_results/atom_rviz_calibration";
  }
  QApplication app(argc, argv);
  ros::AsyncSpinner spinner(2);  // the test's own servers and recorders (the tabs pump their own queues)
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
