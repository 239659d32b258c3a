// Qt-level tests of the Configuration tab's newer parts, against the fake config_tool and
// recording Trigger services: the running nodes asked to reload after Update File (and what each
// answered), the printable target, and the Joints & TFs sub-tab (joints' parameters, additional
// transforms).
#include <gtest/gtest.h>

#include <QAction>
#include <QComboBox>
#include <QCompleter>
#include <QDir>
#include <QFile>
#include <QInputDialog>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QAbstractItemView>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>

#include <std_srvs/Trigger.h>

#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/configuration/config_joints.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "atom_rviz_calibration/tabs/configuration/live_check.h"
#include "atom_rviz_calibration/tabs/configuration/node_reload.h"
#include "atom_rviz_calibration/tabs/configuration/printable_target.h"
#include "config_fixture.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
class ConfigMoreTest : public ConfigFileTest
{
protected:
  /** Type an edit into the world link and press Update File; waits for the save and the nodes' answers. */
  void saveAnEdit(ConfigurationTab& tab)
  {
    QTest::keyClicks(child<QLineEdit>(&tab, "worldLinkEdit"), "_x");
    QTest::mouseClick(child<QPushButton>(&tab, "updateButton"), Qt::LeftButton);
    ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("Saved"); }, 8000)) << statusOf(&tab);
    ASSERT_TRUE(waitFor([&]() { return !tab.nodeReload()->busy(); }, 8000));
  }
  QString hint(ConfigurationTab& tab) { return child<QLabel>(&tab, "restartHintLabel")->text(); }
  QJsonObject saved() { return QJsonDocument::fromJson(readFile(config_path_ + ".saved.json").toUtf8()).object(); }
};

/** A recording Trigger service answering @p ok with @p message. */
struct FakeTrigger
{
  FakeTrigger(const std::string& name, bool ok, const std::string& message)
  {
    server = ros::NodeHandle().advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        name, [this, ok, message](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          ++calls;
          res.success = ok;
          res.message = message;
          return true;
        });
  }
  ros::ServiceServer server;
  std::atomic<int> calls{ 0 };
};

QToolButton* paramsButton(ConfigurationTab& tab, const QString& joint)
{
  return tab.findChild<QToolButton*>("jointParams_" + joint);
}
}  // namespace

TEST_F(ConfigMoreTest, UpdateFileAsksTheRunningNodesToReloadAndSaysWhatEachAnswered)
{
  FakeTrigger collect("/collect_data/reload_config", true, "reloaded: world_link changed");
  FakeTrigger estimate("/set_initial_estimate/reload_config", false,
                       "cannot apply live: the sensors changed; restart set_initial_estimate");
  ConfigurationTab tab;
  load(tab);
  EXPECT_EQ(collect.calls, 0) << "a load asks nothing";
  saveAnEdit(tab);
  EXPECT_EQ(collect.calls, 1);
  EXPECT_EQ(estimate.calls, 1);
  EXPECT_EQ(tab.nodeReload()->outcome("collect_data"), NodeReload::Outcome::Reloaded);
  EXPECT_EQ(tab.nodeReload()->outcome("set_initial_estimate"), NodeReload::Outcome::MustRestart);
  EXPECT_TRUE(hint(tab).contains("✓ collect_data reloaded the saved config: reloaded: world_link changed")) << hint(tab);
  EXPECT_TRUE(hint(tab).contains("⚠ set_initial_estimate must be restarted to use it (cannot apply live: the sensors changed"))
      << hint(tab);
  EXPECT_TRUE(hint(tab).contains("roslaunch atom_rviz_calibration set_initial_estimate.launch")) << hint(tab);
}

TEST_F(ConfigMoreTest, NodesWithoutReloadOrNotRunningAreNamed)
{
  // collect_data runs but has no reload service (an older one); set_initial_estimate is not running.
  FakeTrigger old_collect("/collect_data/save_collection", true, "saved");
  ConfigurationTab tab;
  load(tab);
  saveAnEdit(tab);
  EXPECT_EQ(tab.nodeReload()->outcome("collect_data"), NodeReload::Outcome::MustRestart);
  EXPECT_EQ(tab.nodeReload()->outcome("set_initial_estimate"), NodeReload::Outcome::NotRunning);
  EXPECT_TRUE(hint(tab).contains("collect_data keeps the config it started with (it has no reload_config): restart it"))
      << hint(tab);
  EXPECT_TRUE(hint(tab).contains("set_initial_estimate is not running: it reads the saved file when it starts"))
      << hint(tab);
  EXPECT_EQ(old_collect.calls, 0) << "only asked whether it is advertised";
}

TEST_F(ConfigMoreTest, PrintableTargetWritesTheFilesAndSaysThePaper)
{
  ConfigurationTab tab;
  auto* button = child<QPushButton>(&tab, "printTargetButton");
  EXPECT_FALSE(button->isEnabled()) << "nothing to draw before a config is loaded";
  load(tab);
  ASSERT_TRUE(button->isEnabled());
  QTest::mouseClick(button, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !tab.printableTarget()->busy() && !tab.printableTarget()->targets().isEmpty(); }, 8000))
      << child<QLabel>(&tab, "targetLabel")->text();
  const QString folder = QFileInfo(config_path_).absoluteDir().filePath("targets");
  EXPECT_EQ(tab.printableTarget()->outputFolder(), folder);
  const PrintedTarget t = tab.printableTarget()->targets().first();
  EXPECT_EQ(t.pdf, folder + "/pattern_1.pdf");
  EXPECT_TRUE(readFile(t.pdf).contains("target " + config_path_ + " --out " + folder)) << readFile(t.pdf);
  EXPECT_TRUE(QFile::exists(t.png));
  const QString text = child<QLabel>(&tab, "targetLabel")->text();
  EXPECT_TRUE(text.contains("<b>pattern_1</b>: 800 × 600 mm, fits A1 landscape")) << text;
  EXPECT_TRUE(text.contains("href=\"file://" + t.pdf + "\"")) << text;
  EXPECT_TRUE(text.contains("Print at 100 %")) << text;
  EXPECT_FALSE(text.contains("unsaved")) << text;

  // Edits pending: the target comes from the saved file, and it says so.
  QTest::keyClicks(child<QLineEdit>(&tab, "sizeEdit"), "5");
  QTest::mouseClick(button, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return child<QLabel>(&tab, "targetLabel")->text().contains("unsaved change"); }, 8000))
      << child<QLabel>(&tab, "targetLabel")->text();
}

TEST_F(ConfigMoreTest, AConfigToolWithoutTargetSaysWhatToDo)
{
  qputenv("FAKE_CONFIG_TOOL_OLD", "1");
  ConfigurationTab tab;
  load(tab);
  QTest::mouseClick(child<QPushButton>(&tab, "printTargetButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return child<QLabel>(&tab, "targetLabel")->text().contains("cannot write printable"); }, 8000))
      << child<QLabel>(&tab, "targetLabel")->text();
}

TEST_F(ConfigMoreTest, JointsAndAdditionalTransformsAreEditedAndSentAsTheirMappings)
{
  ConfigurationTab tab;
  load(tab);
  auto* joints = child<QTableWidget>(&tab, "jointsTable");
  auto* tfs = child<QTableWidget>(&tab, "additionalTfsTable");
  ASSERT_EQ(joints->rowCount(), 2);
  EXPECT_EQ(joints->item(0, 0)->text(), "elbow_joint");
  ASSERT_NE(paramsButton(tab, "wrist_joint"), nullptr);
  EXPECT_EQ(paramsButton(tab, "wrist_joint")->text(), "origin_x, origin_z");
  ASSERT_EQ(tfs->rowCount(), 1);
  EXPECT_EQ(child<QLineEdit>(&tab, "tfParent_pattern_mount")->text(), "ee_link");
  // The description's joints are offered (after `links`).
  auto* names = child<QComboBox>(&tab, "jointNameCombo");
  ASSERT_TRUE(waitFor([&]() { return names->count() == 4; }, 8000)) << names->count();
  EXPECT_EQ(names->itemData(0, Qt::ToolTipRole).toString(), "revolute: base_link → upper_arm");

  names->setCurrentText("shoulder_lift_joint");
  QTest::mouseClick(child<QPushButton>(&tab, "addJointButton"), Qt::LeftButton);
  EXPECT_EQ(joints->rowCount(), 3);
  EXPECT_EQ(paramsButton(tab, "shoulder_lift_joint")->text(), "position_bias");
  EXPECT_FALSE(tab.jointsPage()->addJoint("elbow_joint").isEmpty()) << "listed twice";
  tab.findChild<QAction*>("jointParam_wrist_joint_origin_yaw")->trigger();
  EXPECT_EQ(paramsButton(tab, "wrist_joint")->text(), "origin_x, origin_z, origin_yaw");
  joints->selectRow(0);  // elbow_joint
  QTest::mouseClick(child<QPushButton>(&tab, "removeJointButton"), Qt::LeftButton);
  EXPECT_EQ(joints->rowCount(), 2);

  auto* timer = new QTimer;
  QObject::connect(timer, &QTimer::timeout, [timer]() {
    if (auto* dlg = qobject_cast<QInputDialog*>(QApplication::activeModalWidget()))
    {
      dlg->setTextValue("board_mount");
      dlg->accept();
      timer->stop();
      timer->deleteLater();
    }
  });
  timer->start(10);
  QTest::mouseClick(child<QPushButton>(&tab, "addTfButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return tfs->rowCount() == 2; }, 3000));
  // Live check: the new transform has no links yet, so its row is marked.
  ASSERT_TRUE(waitFor([&]() { return !tab.liveCheck()->busy() && tab.jointsPage()->markedRows() == 1; }, 8000))
      << statusOf(&tab);
  EXPECT_TRUE(child<QLineEdit>(&tab, "tfChild_board_mount")->property("invalid").toBool());
  QTest::keyClicks(child<QLineEdit>(&tab, "tfParent_board_mount"), "ee_link");
  QTest::keyClicks(child<QLineEdit>(&tab, "tfChild_board_mount"), "pattern_link");
  EXPECT_FALSE(child<QLineEdit>(&tab, "tfChild_board_mount")->property("invalid").toBool()) << "unmarked as it is typed";
  ASSERT_TRUE(waitFor([&]() { return !tab.liveCheck()->busy(); }, 8000));
  EXPECT_EQ(tab.jointsPage()->markedRows(), 0) << statusOf(&tab);

  QTest::mouseClick(child<QPushButton>(&tab, "updateButton"), Qt::LeftButton);
  // The answer, not the file: the fake may still be writing it when it appears.
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("Saved"); }, 8000)) << statusOf(&tab);
  const QJsonObject sent = saved();
  const QJsonObject j = sent.value("joints").toObject();
  EXPECT_EQ(j.keys(), (QStringList{ "shoulder_lift_joint", "wrist_joint" }));
  EXPECT_EQ(j.value("wrist_joint").toObject().value("params_to_calibrate").toArray(),
            (QJsonArray{ "origin_x", "origin_z", "origin_yaw" }));
  const QJsonObject t = sent.value("additional_tfs").toObject();
  EXPECT_EQ(t.keys(), (QStringList{ "board_mount", "pattern_mount" }));
  EXPECT_EQ(t.value("board_mount").toObject().value("child_link").toString(), "pattern_link");
}

TEST_F(ConfigMoreTest, EveryLinkCanBeListedFromAFrameField)
{
  ConfigurationTab tab;
  tab.show();
  load(tab);
  auto* parent = child<QLineEdit>(&tab, "sensorParentLinkEdit");
  ASSERT_TRUE(waitFor([&]() { return parent->completer() != nullptr; }, 8000));
  auto* list = tab.findChild<QAction*>("sensorParentLinkEdit_links");
  ASSERT_NE(list, nullptr) << "no drop-down in the frame field";
  child<QTabWidget>(&tab, "subTabs")->setCurrentIndex(2);
  list->trigger();
  ASSERT_TRUE(waitFor([&]() { return parent->completer()->popup()->isVisible(); }, 2000));
  EXPECT_EQ(parent->completer()->completionCount(), 14) << "every link, not only those matching the text";
  // Choosing one is an edit (checked and sent like typing).
  const QModelIndex ee = parent->completer()->completionModel()->index(2, 0);
  EXPECT_EQ(ee.data().toString(), "ee_link");
  parent->completer()->popup()->setCurrentIndex(ee);
  QTest::keyClick(parent->completer()->popup(), Qt::Key_Return);
  EXPECT_EQ(parent->text(), "ee_link");
  EXPECT_EQ(tab.pendingChanges().value("sensors.hand_camera.parent_link").toString(), "ee_link");
}
