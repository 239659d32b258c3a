// Qt-level tests of the Configuration tab as you type: edits checked live (debounced, by the core
// through config_tool, nothing written), a fixed field unmarked at once, Load File asking before it
// discards edits, the restart line, frames offered from the description's links, sensors added and
// removed; against the fake config_tool (and its older form without --dry-run / links) and once
// against the real one.
#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QCompleter>
#include <QDir>
#include <QFile>
#include <QInputDialog>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

#include "atom_rviz_calibration/common/qt_compat.h"
#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "atom_rviz_calibration/tabs/configuration/config_form.h"
#include "atom_rviz_calibration/tabs/configuration/live_check.h"
#include "config_fixture.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
class LiveConfigTest : public ConfigFileTest
{
protected:
  bool checked(ConfigurationTab& tab)
  {
    return waitFor([&]() { return !tab.liveCheck()->busy(); }, 8000);
  }
  QStringList hidden() { return QDir(QFileInfo(config_path_).absolutePath()).entryList({ ".*" }, QDir::Files | QDir::Hidden); }
};
}  // namespace

TEST_F(LiveConfigTest, EditsAreCheckedAsYouTypeAndAFixedFieldIsUnmarkedAtOnce)
{
  ConfigurationTab tab;
  load(tab);
  auto* size = child<QLineEdit>(&tab, "sizeEdit");
  size->clear();
  QTest::keyClicks(size, "-0.06");  // five edits in quick succession: one check
  ASSERT_TRUE(checked(tab));
  EXPECT_TRUE(size->property("invalid").toBool()) << "marked without Update File";
  EXPECT_TRUE(statusOf(&tab).contains("checked: 1 problem")) << statusOf(&tab);
  EXPECT_EQ(tab.liveCheck()->mode(), LiveCheck::Mode::DryRun);
  const QStringList checks = readFile(config_path_ + ".checks.log").split('\n', kSkipEmptyParts);
  EXPECT_LE(checks.size(), 2) << "not debounced: " << checks.size() << " checks for one burst of typing";
  EXPECT_TRUE(checks.last().contains("\"calibration_patterns.pattern_1.size\": -0.06")) << checks.last();
  EXPECT_FALSE(QFile::exists(config_path_ + ".saved.json")) << "a check writes nothing";

  QTest::keyClick(size, Qt::Key_Backspace);
  EXPECT_FALSE(size->property("invalid").toBool()) << "an edited field stays red until the next check";
  size->clear();
  QTest::keyClicks(size, "0.07");
  ASSERT_TRUE(checked(tab));
  EXPECT_FALSE(size->property("invalid").toBool());
  EXPECT_TRUE(statusOf(&tab).contains("checked: valid")) << statusOf(&tab);
}

TEST_F(LiveConfigTest, AConfigToolWithoutDryRunIsCheckedOnAHiddenCopy)
{
  qputenv("FAKE_CONFIG_TOOL_OLD", "1");
  ConfigurationTab tab;
  load(tab);
  const QString before = readFile(config_path_);
  auto* size = child<QLineEdit>(&tab, "sizeEdit");
  size->clear();
  QTest::keyClicks(size, "-1");
  ASSERT_TRUE(checked(tab));
  EXPECT_EQ(tab.liveCheck()->mode(), LiveCheck::Mode::Copy);
  EXPECT_TRUE(size->property("invalid").toBool()) << statusOf(&tab);
  EXPECT_EQ(readFile(config_path_), before) << "the file itself is never written by a check";
  for (const QString& f : hidden())
    EXPECT_FALSE(f.endsWith(".yml")) << "the copy is left behind: " << f;
  // No links command: the frames stay free text.
  EXPECT_EQ(child<QLineEdit>(&tab, "sensorParentLinkEdit")->completer(), nullptr);
}

TEST_F(LiveConfigTest, LoadFileAsksBeforeItDiscardsEdits)
{
  ConfigurationTab tab;
  load(tab);
  QSignalSpy loaded(&tab, &ConfigurationTab::configLoaded);
  auto* world = child<QLineEdit>(&tab, "worldLinkEdit");
  QTest::keyClicks(world, "_x");
  ASSERT_EQ(tab.pendingChanges().size(), 1);
  auto cancel = answerNextMessageBox(QMessageBox::Cancel);
  QTest::mouseClick(child<QPushButton>(&tab, "loadButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return cancel->seen; }, 3000)) << "no question before discarding the edits";
  EXPECT_TRUE(cancel->text.contains("1 unsaved change(s)")) << cancel->text;
  pump(300);
  EXPECT_EQ(loaded.count(), 0);
  EXPECT_EQ(tab.pendingChanges().size(), 1) << "Cancel keeps the edits";
  auto discard = answerNextMessageBox(QMessageBox::Discard);
  QTest::mouseClick(child<QPushButton>(&tab, "loadButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return loaded.count() == 1; }, 8000));
  EXPECT_TRUE(discard->seen);
  EXPECT_TRUE(tab.pendingChanges().isEmpty());
  EXPECT_EQ(world->text(), "world");
}

TEST_F(LiveConfigTest, RestartLineThrottleUnitAndFramesFromTheLinks)
{
  ConfigurationTab tab;
  load(tab);
  EXPECT_EQ(child<QLabel>(&tab, "label_throttleEdit")->text(), "Throttle (Hz):");
  auto* hint = child<QLabel>(&tab, "restartHintLabel");
  EXPECT_TRUE(hint->text().contains("restart")) << hint->text();
  QCompleter* links = child<QLineEdit>(&tab, "sensorParentLinkEdit")->completer();
  ASSERT_TRUE(waitFor([&]() { return (links = child<QLineEdit>(&tab, "sensorParentLinkEdit")->completer()) != nullptr; }))
      << "the description's links are not offered";
  EXPECT_EQ(links->model()->rowCount(), 14);
  EXPECT_NE(child<QLineEdit>(&tab, "worldLinkEdit")->completer(), nullptr);
  auto* world = child<QLineEdit>(&tab, "worldLinkEdit");
  world->clear();
  QTest::keyClicks(world, "base_link");
  QTest::mouseClick(child<QPushButton>(&tab, "updateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("Saved"); }, 8000)) << statusOf(&tab);
  // No node runs here: each line says it reads the saved file when it starts.
  ASSERT_TRUE(waitFor([&]() { return hint->text().count("is not running: it reads the saved file when it starts") == 2; },
                      8000))
      << hint->text();
}

TEST_F(LiveConfigTest, SensorsCanBeAddedAndRemoved)
{
  ConfigurationTab tab;
  load(tab);
  auto* combo = child<QComboBox>(&tab, "sensorCombo");
  ASSERT_EQ(combo->count(), 4);
  // Add: the name from a dialog, then its fields.
  auto* timer = new QTimer;
  QObject::connect(timer, &QTimer::timeout, [timer]() {
    if (auto* dlg = qobject_cast<QInputDialog*>(QApplication::activeModalWidget()))
    {
      dlg->setTextValue("left_camera");
      dlg->accept();
      timer->stop();
      timer->deleteLater();
    }
  });
  timer->start(10);
  QTest::mouseClick(child<QPushButton>(&tab, "addSensorButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return combo->count() == 5; }, 3000));
  EXPECT_EQ(combo->currentText(), "left_camera");
  EXPECT_TRUE(child<QLineEdit>(&tab, "topicNameEdit")->text().isEmpty());
  QTest::keyClicks(child<QLineEdit>(&tab, "topicNameEdit"), "/left/image_raw");
  QTest::keyClicks(child<QLineEdit>(&tab, "sensorLinkEdit"), "left_optical");
  QTest::keyClicks(child<QLineEdit>(&tab, "sensorParentLinkEdit"), "base_link");
  QTest::keyClicks(child<QLineEdit>(&tab, "sensorChildLinkEdit"), "left_link");
  // A new sensor is one entry, its fields in it (config_tool save adds it whole).
  ASSERT_TRUE(tab.pendingChanges().contains("sensors.left_camera"));
  EXPECT_EQ(tab.pendingChanges().value("sensors.left_camera").toObject().value("topic_name").toString(), "/left/image_raw");
  EXPECT_FALSE(tab.pendingChanges().contains("sensors.left_camera.topic_name"));
  EXPECT_EQ(tab.form()->addSensor("left_camera"), "there is a sensor 'left_camera' already");
  EXPECT_FALSE(tab.form()->addSensor("2cam").isEmpty());

  // Remove lidar2d (asked first): sensors.lidar2d: null, nothing else of the other sensors.
  combo->setCurrentText("lidar2d");
  auto yes = answerNextMessageBox(QMessageBox::Yes);
  QTest::mouseClick(child<QPushButton>(&tab, "removeSensorButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return yes->seen && combo->findText("lidar2d") < 0; }, 3000));
  EXPECT_TRUE(yes->text.contains("lidar2d"));
  QTest::mouseClick(child<QPushButton>(&tab, "updateButton"), Qt::LeftButton);
  // The answer, not the file: the fake may still be writing it when it appears.
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("Saved"); }, 8000)) << statusOf(&tab);
  const QJsonObject sent = QJsonDocument::fromJson(readFile(config_path_ + ".saved.json").toUtf8()).object();
  EXPECT_FALSE(sent.contains("sensors")) << "the other sensors are not rewritten";
  ASSERT_TRUE(sent.contains("sensors.lidar2d"));
  EXPECT_TRUE(sent.value("sensors.lidar2d").isNull());
  const QJsonObject added = sent.value("sensors.left_camera").toObject();
  EXPECT_EQ(added.value("topic_name").toString(), "/left/image_raw");
  EXPECT_EQ(added.value("link").toString(), "left_optical");
  EXPECT_EQ(sent.keys(), (QStringList{ "sensors.left_camera", "sensors.lidar2d" })) << "no edit of another sensor";
}

TEST_F(LiveConfigTest, LoadFileFindsAPackageOnceThenOnlyLoads)
{
  const QString log = dir_.filePath("calls.log");
  qputenv("FAKE_CONFIG_TOOL_LOG", log.toUtf8());
  qputenv("FAKE_CONFIG_PATH", config_path_.toUtf8());
  ConfigurationTab tab;
  tab.configTool()->setCommand(QString::fromStdString(g_fake_config_tool), {});
  QSignalSpy loaded(&tab, &ConfigurationTab::configLoaded);
  child<QLineEdit>(&tab, "packageEdit")->setText("fake_calibration");
  for (int click = 1; click <= 2; ++click)
  {
    QTest::mouseClick(child<QPushButton>(&tab, "loadButton"), Qt::LeftButton);
    ASSERT_TRUE(waitFor([&]() { return loaded.count() == click && !tab.configTool()->busy(); }, 8000)) << statusOf(&tab);
  }
  qunsetenv("FAKE_CONFIG_TOOL_LOG");
  const QStringList calls = readFile(log).split('\n', kSkipEmptyParts);
  EXPECT_EQ(calls.filter(QRegularExpression("^find ")).size(), 1) << calls.join(" | ");
  EXPECT_EQ(calls.filter(QRegularExpression("^load ")).size(), 2) << calls.join(" | ");
  EXPECT_EQ(tab.configPath(), config_path_);
}

TEST(LiveConfigRealCore, TheRealConfigToolChecksAnEditWithoutWritingTheFile)
{
  const QString tool = findPackageExecutable("atom_rviz_calibration", "config_tool");
  if (tool.isEmpty() || g_demo_config.empty())
    GTEST_SKIP() << "config_tool not built";
  QTemporaryDir dir;
  const QString copy = dir.filePath("config.yml");
  ASSERT_TRUE(QFile::copy(QString::fromStdString(g_demo_config), copy));
  const QString before = readFile(copy);
  ConfigurationTab tab;
  tab.configTool()->setCommand(tool, {});
  tab.loadPath(copy);
  ASSERT_TRUE(waitFor([&]() { return !tab.configPath().isEmpty() && !tab.configTool()->busy(); }, 15000)) << statusOf(&tab);
  auto* size = child<QLineEdit>(&tab, "sizeEdit");
  size->clear();
  QTest::keyClicks(size, "-1");
  ASSERT_TRUE(waitFor([&]() { return size->property("invalid").toBool(); }, 15000)) << statusOf(&tab);
  ASSERT_TRUE(waitFor([&]() { return !tab.liveCheck()->busy(); }, 15000));
  EXPECT_EQ(readFile(copy), before);
  EXPECT_EQ(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden), QStringList{ "config.yml" }) << "nothing left behind";
}
