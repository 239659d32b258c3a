// Qt-level tests of the Configuration tab against the fake config_tool (test/panel/) and, once,
// the real one on the demo config.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLineEdit>
#include <QListWidget>
#include <QPushButton>
#include <QSignalSpy>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTest>

#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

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

namespace
{
QStringList comboItems(QComboBox* combo)
{
  QStringList items;
  for (int i = 0; i < combo->count(); ++i)
    items << combo->itemText(i);
  return items;
}
}  // namespace

TEST_F(ConfigurationTabTest, ComboListsComeFromConfigToolSchema)
{
  ASSERT_TRUE(waitFor([&]() { return tab_.schemaDone(); }, 8000));
  EXPECT_EQ(comboItems(child<QComboBox>(&tab_, "modalityCombo")), (QStringList{ "rgb", "depth", "lidar3d", "lidar2d" }));
  EXPECT_EQ(comboItems(child<QComboBox>(&tab_, "patternTypeCombo")), (QStringList{ "chessboard", "charuco" }));
  const QStringList dictionaries = comboItems(child<QComboBox>(&tab_, "dictionaryCombo"));
  EXPECT_EQ(dictionaries.size(), 6) << dictionaries.join(' ').toStdString();  // the fake's list, nothing built in
  EXPECT_TRUE(dictionaries.contains("DICT_APRILTAG_36h11"));
  tab_.loadPath(config_path_);
  ASSERT_TRUE(waitFor([&]() { return !tab_.configPath().isEmpty() && idle(); }, 8000));
  EXPECT_EQ(child<QComboBox>(&tab_, "dictionaryCombo")->currentText(), "DICT_5X5_100");
  EXPECT_EQ(child<QComboBox>(&tab_, "patternTypeCombo")->currentText(), "charuco");
  EXPECT_EQ(comboItems(child<QComboBox>(&tab_, "dictionaryCombo")).size(), 6) << "the file's value is one of them";
}

TEST_F(ConfigurationTabTest, SchemaFailureIsSaidAndTheFileStillLoads)
{
  qputenv("FAKE_CONFIG_SCHEMA", "fail");
  ASSERT_TRUE(waitFor([&]() { return tab_.schemaDone(); }, 8000));
  qunsetenv("FAKE_CONFIG_SCHEMA");
  EXPECT_TRUE(statusOf(&tab_).contains("schema failed")) << statusOf(&tab_).toStdString();
  EXPECT_TRUE(statusOf(&tab_).contains("fake failure")) << statusOf(&tab_).toStdString();
  tab_.loadPath(config_path_);
  ASSERT_TRUE(waitFor([&]() { return !tab_.configPath().isEmpty() && idle(); }, 8000));
  EXPECT_EQ(child<QComboBox>(&tab_, "dictionaryCombo")->currentText(), "DICT_5X5_100") << "the file's value is shown";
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
