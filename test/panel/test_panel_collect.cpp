// Qt-level tests of the Collect Data tab's trust parts: the "ready to save" lights and the
// auto-save switch (against a recording collect_data in this process), the tree's marks for
// partial detections and collections calibrate drops, and the seed spin box while typing.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QTest>
#include <QTreeWidget>

#include <visualization_msgs/InteractiveMarkerFeedback.h>

#include "atom_rviz_calibration/tabs/collect_data/collect_data_tab.h"
#include "atom_rviz_calibration/tabs/collect_data/readiness_view.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;
using visualization_msgs::InteractiveMarkerFeedback;

namespace
{
QLabel* label(QWidget* w, const QString& name)
{
  return w->findChild<QLabel*>(name);
}

bool readinessUp(CollectDataTab& tab, FakeCollectData& fake)
{
  return waitFor([&]() { return tab.backend()->available() && fake.readinessConnected(); }, 8000);
}
}  // namespace

TEST(CollectDataReadiness, LightsReasonsAndTheOverallState)
{
  FakeCollectData fake(2, false);
  CollectDataTab tab;
  tab.initializeRos();
  ASSERT_TRUE(readinessUp(tab, fake));
  pump(200);  // the availability reached the view
  fake.publishReadiness({ { "hand_camera", true, true, true, "" },
                          { "lidar3d", true, false, true, "moving (board centroid moved 12 mm)" },
                          { "lidar2d", false, false, true, "pattern not detected" } },
                        false, "not ready: lidar3d: moving (board centroid moved 12 mm)");
  ASSERT_TRUE(waitFor([&]() { return label(&tab, "light_lidar2d") != nullptr; })) << "no light per sensor";
  ReadinessView* view = tab.readiness();
  EXPECT_EQ(view->light("hand_camera"), Light::Ready);
  EXPECT_EQ(view->light("lidar3d"), Light::Blocked);
  EXPECT_EQ(view->light("lidar2d"), Light::NotDetected);
  EXPECT_EQ(label(&tab, "reason_hand_camera")->text(), "ready");
  EXPECT_EQ(label(&tab, "reason_lidar3d")->text(), "moving (board centroid moved 12 mm)");
  EXPECT_TRUE(label(&tab, "light_lidar3d")->toolTip().contains("still ✗")) << label(&tab, "light_lidar3d")->toolTip();
  EXPECT_TRUE(label(&tab, "light_lidar3d")->toolTip().contains("moving (board centroid")) << "the reason is the tooltip";
  EXPECT_TRUE(label(&tab, "light_hand_camera")->styleSheet().contains("#2e7d32"));
  EXPECT_TRUE(label(&tab, "light_lidar3d")->styleSheet().contains("#c62828"));
  EXPECT_TRUE(label(&tab, "light_lidar2d")->styleSheet().contains("#e68a00"));
  auto* summary = child<QLabel>(&tab, "readinessSummaryLabel");
  EXPECT_TRUE(summary->text().contains("not ready: lidar3d: moving")) << summary->text();
  EXPECT_TRUE(summary->styleSheet().contains("#c62828"));
  EXPECT_FALSE(view->ready());

  fake.publishReadiness({ { "hand_camera", true, true, true, "" }, { "lidar3d", true, true, true, "" },
                          { "lidar2d", true, true, true, "" } },
                        true, "ready to save");
  ASSERT_TRUE(waitFor([&]() { return view->ready(); }));
  EXPECT_EQ(view->light("lidar3d"), Light::Ready);
  EXPECT_EQ(summary->text(), "ready to save");
  EXPECT_TRUE(summary->styleSheet().contains("#2e7d32"));

  // A readiness that stops coming is not shown as current.
  ASSERT_TRUE(waitFor([&]() { return summary->text().contains("not updated"); }, 5000)) << summary->text();
}

TEST(CollectDataReadiness, AutoSaveSwitchAsksTheNodeAndFollowsIt)
{
  FakeCollectData fake(2, false);
  CollectDataTab tab;
  tab.initializeRos();
  ASSERT_TRUE(readinessUp(tab, fake));
  auto* sw = child<QCheckBox>(&tab, "autoSaveCheck");
  EXPECT_FALSE(sw->isEnabled()) << "the node's state is not known before its first readiness";
  pump(200);
  fake.publishReadiness({ { "hand_camera", true, true, true, "" } }, true, "ready to save");
  ASSERT_TRUE(waitFor([&]() { return sw->isEnabled(); })) << sw->toolTip();
  EXPECT_FALSE(sw->isChecked());

  QTest::mouseClick(sw, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return fake.autoSaveCalls() == 1; }));
  EXPECT_TRUE(fake.autoSave());
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("auto-save on"); })) << statusOf(&tab);
  EXPECT_TRUE(sw->isChecked());

  // While it is on, collections the node saves by itself show up without a click.
  auto* tree = child<QTreeWidget>(&tab, "collectionsTree");
  ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 2; }));
  fake.addCollection();
  ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 3; }, 6000)) << "auto-saved collection not shown";
  EXPECT_TRUE(statusOf(&tab).contains("Auto-saved collection 002")) << statusOf(&tab);

  // The switch shows the node's field, whoever changed it.
  ros::NodeHandle nh;
  ros::ServiceClient off = nh.serviceClient<std_srvs::SetBool>("/collect_data/set_auto_save");
  std_srvs::SetBool srv;
  srv.request.data = false;
  ASSERT_TRUE(off.call(srv));
  fake.publishReadiness({ { "hand_camera", true, true, true, "" } }, true, "ready to save");
  ASSERT_TRUE(waitFor([&]() { return !sw->isChecked(); }));
  EXPECT_FALSE(tab.readiness()->autoSave());
}

TEST(CollectDataReadiness, WithoutTheTopicTheViewSaysSoAndTheSwitchIsOff)
{
  FakeCollectData fake(1, false, false);  // an older collect_data: no readiness, no set_auto_save
  CollectDataTab tab;
  tab.initializeRos();
  ASSERT_TRUE(waitFor([&]() { return tab.backend()->available(); }, 8000));
  auto* summary = child<QLabel>(&tab, "readinessSummaryLabel");
  ASSERT_TRUE(waitFor([&]() { return summary->text().contains("publishes no /collect_data/readiness"); }, 6000))
      << summary->text();
  EXPECT_FALSE(child<QCheckBox>(&tab, "autoSaveCheck")->isEnabled());
  EXPECT_TRUE(child<QCheckBox>(&tab, "autoSaveCheck")->toolTip().contains("set_auto_save"));
  EXPECT_TRUE(child<QPushButton>(&tab, "saveButton")->isEnabled()) << "saving still works (the node says why it refuses)";
}

TEST(CollectDataTree, PartialDetectionsAndDroppedCollectionsAreMarked)
{
  FakeCollectData fake(5, false);
  CollectDataTab tab;
  tab.initializeRos();
  auto* tree = child<QTreeWidget>(&tab, "collectionsTree");
  ASSERT_TRUE(waitFor([&]() { return tree->topLevelItemCount() == 5; }, 8000));
  // 000: lidar3d did not detect it -> calibrate drops the collection (without -uic).
  QTreeWidgetItem* c0 = tree->topLevelItem(0);
  EXPECT_EQ(c0->text(1), "1/2 ⚠ dropped");
  EXPECT_EQ(c0->data(1, Qt::UserRole).toString(), "dropped");
  EXPECT_TRUE(c0->toolTip(1).contains("not detected by lidar3d")) << c0->toolTip(1);
  EXPECT_TRUE(c0->toolTip(1).contains("-uic"));
  EXPECT_TRUE(c0->child(1)->text(1).contains("no"));
  // 001: complete.
  EXPECT_EQ(tree->topLevelItem(1)->text(1), "2/2 ✓");
  EXPECT_EQ(tree->topLevelItem(1)->child(0)->text(1), "✓ yes");
  // 004: hand_camera saw one corner less than the pattern has: partial, not "yes".
  QTreeWidgetItem* c4 = tree->topLevelItem(4);
  EXPECT_EQ(c4->text(1), "2/2 ◐ partial");
  EXPECT_EQ(c4->child(0)->text(1), "◐ partial");
  EXPECT_EQ(c4->child(0)->text(2), "1/2");
  EXPECT_NE(c4->foreground(1).color(), tree->topLevelItem(1)->foreground(1).color()) << "partial looks different";
  EXPECT_NE(c0->foreground(1).color(), c4->foreground(1).color());
}

TEST(CollectDataSeed, TheSpinBoxKeepsWhatTheUserTypesWhileTheMarkerMoves)
{
  FakeCollectData fake(0, false);
  Recorder<InteractiveMarkerFeedback> feedback("/data_labeler/feedback");
  CollectDataTab tab;
  tab.initializeRos();
  tab.setConfig(demoSummary());
  tab.show();
  QApplication::setActiveWindow(&tab);
  ASSERT_TRUE(QTest::qWaitForWindowActive(&tab, 3000));
  ASSERT_TRUE(waitFor([&]() { return tab.backend()->available() && fake.markerConnected() && feedback.connected(); }));
  auto* x = child<QDoubleSpinBox>(&tab, "seedXSpin");
  fake.publishSeed("lidar3d", "lidar3d", 0.94, 1.26, -0.10);
  ASSERT_TRUE(waitFor([&]() { return x->isEnabled() && std::abs(x->value() - 0.94) < 1e-9; }));

  x->setFocus();
  ASSERT_TRUE(waitFor([&]() { return x->hasFocus(); }));
  x->selectAll();
  QTest::keyClicks(x, "1.5");
  ASSERT_TRUE(x->text().startsWith("1.5")) << x->text();
  // The labeller follows the board: its marker keeps moving while the user types.
  for (double seed : { 0.70, 0.71, 0.72 })
  {
    fake.publishSeed("lidar3d", "lidar3d", seed, 1.26, -0.10);
    pump(80);
  }
  EXPECT_TRUE(x->text().startsWith("1.5")) << "the text changed under the cursor: " << x->text();
  EXPECT_EQ(feedback.count(), 0u);
  QTest::keyClick(x, Qt::Key_Return);
  ASSERT_TRUE(waitFor([&]() { return feedback.count() == 1; }));
  EXPECT_NEAR(feedback.last().pose.position.x, 1.5, 1e-9);

  // Done typing (the focus went elsewhere): the widgets follow the marker again.
  child<QPushButton>(&tab, "refreshButton")->setFocus();
  pump(400);  // past the echo window
  fake.publishSeed("lidar3d", "lidar3d", 0.80, 1.26, -0.10);
  ASSERT_TRUE(waitFor([&]() { return std::abs(x->value() - 0.80) < 1e-9; })) << x->value();
}
