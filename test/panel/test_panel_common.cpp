// Qt-level tests of the pieces the tabs share: the slider + spin box widget and the
// interactive-marker mirror (echo suppression, hold, feedback).
#include <gtest/gtest.h>

#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QSlider>

#include <atomic>
#include <limits>

#include <ros/ros.h>
#include <visualization_msgs/InteractiveMarkerFeedback.h>
#include <visualization_msgs/InteractiveMarkerInit.h>
#include <visualization_msgs/InteractiveMarkerUpdate.h>

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/common/marker_mirror.h"
#include "atom_rviz_calibration/common/slider_spin_box.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;
using visualization_msgs::InteractiveMarkerFeedback;

namespace
{
geometry_msgs::Pose poseAt(double x, double y, double z)
{
  geometry_msgs::Pose p;
  p.position.x = x;
  p.position.y = y;
  p.position.z = z;
  p.orientation.w = 1.0;
  return p;
}
}  // namespace

// ================================================================== SliderSpinBox

TEST(SliderSpinBox, SliderAndSpinBoxFollowEachOther)
{
  SliderSpinBox w;
  w.configure(-5.0, 5.0, 3, 0.001, " m", 1000.0);
  w.setChildNames("x");
  QSlider* slider = w.findChild<QSlider*>("xSlider");
  QDoubleSpinBox* spin = w.findChild<QDoubleSpinBox*>("xSpin");
  ASSERT_NE(slider, nullptr);
  ASSERT_NE(spin, nullptr);
  EXPECT_EQ(slider->minimum(), -5000);
  EXPECT_EQ(slider->maximum(), 5000);
  EXPECT_EQ(spin->suffix(), " m");
  EXPECT_EQ(spin->decimals(), 3);
  QSignalSpy edited(&w, &SliderSpinBox::valueEdited);

  w.setValue(0.25);  // following a remote value: shown, never echoed
  EXPECT_EQ(slider->value(), 250);
  EXPECT_DOUBLE_EQ(spin->value(), 0.25);
  EXPECT_EQ(edited.count(), 0);

  slider->setValue(-1200);  // 1 mm per slider step
  ASSERT_EQ(edited.count(), 1);
  EXPECT_DOUBLE_EQ(edited.last().at(0).toDouble(), -1.2);
  EXPECT_DOUBLE_EQ(w.value(), -1.2);

  spin->setValue(3.0);
  ASSERT_EQ(edited.count(), 2);
  EXPECT_EQ(slider->value(), 3000);

  w.setValue(9.0);  // outside the range: clamped
  EXPECT_DOUBLE_EQ(w.value(), 5.0);
  EXPECT_EQ(slider->value(), 5000);
  EXPECT_EQ(edited.count(), 2);

  EXPECT_FALSE(w.isDragging());
  slider->setSliderDown(true);
  EXPECT_TRUE(w.isDragging());
}

TEST(SliderSpinBox, AnglesInTenthsOfADegree)
{
  SliderSpinBox w;
  w.configure(-180.0, 180.0, 1, 0.1, " °", 10.0);
  QSignalSpy edited(&w, &SliderSpinBox::valueEdited);
  w.slider()->setValue(455);
  ASSERT_EQ(edited.count(), 1);
  EXPECT_DOUBLE_EQ(w.value(), 45.5);
  EXPECT_EQ(w.slider()->maximum(), 1800);
}

// ================================================================== MarkerMirror

TEST(MarkerMirror, FollowsTheServerAndSuppressesEchoesOfItsOwnPoses)
{
  Recorder<InteractiveMarkerFeedback> feedback("/mirror_test/feedback");
  MarkerMirror mirror("/mirror_test");
  mirror.initializeRos();
  ASSERT_TRUE(waitFor([&]() { return feedback.connected(); }));
  QSignalSpy changed(&mirror, &MarkerMirror::poseChanged);

  EXPECT_FALSE(mirror.known("lidar2d"));
  mirror.applyAnnounced("lidar2d", "base_link", poseAt(0.32, 0.0, 0.4));
  ASSERT_EQ(changed.count(), 1);
  EXPECT_EQ(changed.last().at(0).toString(), "lidar2d");
  EXPECT_TRUE(changed.last().at(1).toBool()) << "first announcement";
  EXPECT_TRUE(mirror.known("lidar2d"));
  EXPECT_EQ(mirror.pose("lidar2d").frame, "base_link");
  EXPECT_DOUBLE_EQ(mirror.pose("lidar2d").position[2], 0.4);
  mirror.applyAnnounced("lidar2d", "", poseAt(0.3, 0.0, 0.4));
  ASSERT_EQ(changed.count(), 2);
  EXPECT_FALSE(changed.last().at(1).toBool());
  EXPECT_EQ(mirror.pose("lidar2d").frame, "base_link") << "an empty frame keeps the known one";

  // Moving it: POSE_UPDATE feedback, remembered as its pose.
  MarkerPose moved = mirror.pose("lidar2d");
  moved.position[0] = 0.5;
  moved.orientation = { { 0.0, 0.0, std::sin(0.25), std::cos(0.25) } };
  mirror.publishPose("lidar2d", moved);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == 1; }));
  const InteractiveMarkerFeedback fb = feedback.last();
  EXPECT_EQ(fb.event_type, InteractiveMarkerFeedback::POSE_UPDATE);
  EXPECT_EQ(fb.client_id, MarkerMirror::kClientId);
  EXPECT_EQ(fb.marker_name, "lidar2d");
  EXPECT_EQ(fb.header.frame_id, "base_link");
  EXPECT_NEAR(fb.pose.position.x, 0.5, 1e-12);
  EXPECT_NEAR(fb.pose.orientation.z, std::sin(0.25), 1e-12);
  EXPECT_DOUBLE_EQ(mirror.pose("lidar2d").position[0], 0.5);

  // The server's echo of the older pose, just after: ignored (the widgets would jump back).
  mirror.applyAnnounced("lidar2d", "base_link", poseAt(0.3, 0.0, 0.4));
  EXPECT_EQ(changed.count(), 2);
  EXPECT_DOUBLE_EQ(mirror.pose("lidar2d").position[0], 0.5);
  // Other markers are not held back.
  mirror.applyAnnounced("lidar3d", "tripod_top", poseAt(0.1, 0.2, 0.3));
  EXPECT_EQ(changed.count(), 3);
  // After the echo window the server is followed again.
  pump(MarkerMirror::kEchoWindowMs + 50);
  mirror.applyAnnounced("lidar2d", "base_link", poseAt(0.6, 0.0, 0.4));
  EXPECT_EQ(changed.count(), 4);
  EXPECT_DOUBLE_EQ(mirror.pose("lidar2d").position[0], 0.6);
  EXPECT_EQ(feedback.count(), 1u) << "following the server never publishes feedback";
}

TEST(MarkerMirror, HoldIgnoresTheServerWhileTheUserDrags)
{
  MarkerMirror mirror("/mirror_hold_test");
  bool dragging = true;
  mirror.setHold([&](const QString& name) { return dragging && name == "lidar3d"; });
  QSignalSpy changed(&mirror, &MarkerMirror::poseChanged);
  mirror.applyAnnounced("lidar3d", "lidar3d", poseAt(1, 2, 3));
  EXPECT_EQ(changed.count(), 0);
  EXPECT_FALSE(mirror.known("lidar3d"));
  mirror.applyAnnounced("lidar2d", "lidar2d", poseAt(1, 2, 3));
  EXPECT_EQ(changed.count(), 1);
  dragging = false;
  mirror.applyAnnounced("lidar3d", "lidar3d", poseAt(1, 2, 3));
  EXPECT_EQ(changed.count(), 2);
  EXPECT_TRUE(mirror.known("lidar3d"));
}

TEST(MarkerMirror, ReadsUpdateAndUpdateFullTopics)
{
  ros::NodeHandle nh;
  ros::Publisher update = nh.advertise<visualization_msgs::InteractiveMarkerUpdate>("/mirror_topic_test/update", 10);
  ros::Publisher full = nh.advertise<visualization_msgs::InteractiveMarkerInit>("/mirror_topic_test/update_full", 10, true);
  MarkerMirror mirror("/mirror_topic_test");
  mirror.initializeRos();
  ASSERT_TRUE(waitFor([&]() { return update.getNumSubscribers() > 0 && full.getNumSubscribers() > 0; }));

  visualization_msgs::InteractiveMarkerInit init;
  visualization_msgs::InteractiveMarker m;
  m.name = "hand_camera";
  m.header.frame_id = "ee_link";
  m.pose = poseAt(0.05, -0.01, 0.08);
  init.markers.push_back(m);
  full.publish(init);
  ASSERT_TRUE(waitFor([&]() { return mirror.known("hand_camera"); }));
  EXPECT_EQ(mirror.pose("hand_camera").frame, "ee_link");

  update.publish(poseUpdate("/mirror_topic_test", "hand_camera", "ee_link", 0.07, -0.01, 0.08, 0.0));
  ASSERT_TRUE(waitFor([&]() { return std::abs(mirror.pose("hand_camera").position[0] - 0.07) < 1e-12; }));
}

TEST(BackendLink, ANodeThatComesUpAtStartIsSeenWithinHalfASecond)
{
  BackendLink link("collect_data", "roslaunch atom_rviz_calibration collect_data.launch");
  QElapsedTimer clock;
  clock.start();
  std::atomic<qint64> up_at{ 900 };  // the node comes up 0.9 s after the panel
  link.startPolling([&]() { return clock.elapsed() >= up_at; }, 2000);
  QSignalSpy spy(&link, &BackendLink::availabilityChanged);
  ASSERT_TRUE(waitFor([&]() { return link.available(); }, 4000));
  EXPECT_LT(clock.elapsed() - up_at, 700) << "seen " << clock.elapsed() - up_at << " ms after it came up";
  // Once up, the usual period: a node going away is noticed within it.
  up_at = std::numeric_limits<qint64>::max();
  const qint64 gone = clock.elapsed();
  ASSERT_TRUE(waitFor([&]() { return !link.available(); }, 4000));
  EXPECT_GT(clock.elapsed() - gone, 200) << "polled at the start-up rate after the node came up";
}
