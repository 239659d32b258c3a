// Qt-level tests of the panel as a session: it fits a 1280x800 window docked (twice, too), and
// what the user chose (the LiDAR seed sensor) comes back when RViz reopens the layout, which the
// panel leaves unchanged when nothing was changed.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QDockWidget>
#include <QFile>
#include <QMainWindow>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>

#include <rviz/config.h>

#include "atom_rviz_calibration/calibration_panel.h"
#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/collect_data/collect_data_tab.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

TEST(PanelSession, OneOrTwoPanelsFitA1280x800WindowOnEveryTab)
{
  for (int tab = 0; tab < 4; ++tab)
  {
    QMainWindow window;
    window.setCentralWidget(new QWidget);
    auto* a = new CalibrationPanel;
    auto* b = new CalibrationPanel;
    for (CalibrationPanel* p : { a, b })
    {
      auto* dock = new QDockWidget("ATOM Calibration");
      dock->setWidget(p);
      window.addDockWidget(Qt::LeftDockWidgetArea, dock, Qt::Vertical);
      p->setCurrentTab(tab);
    }
    window.resize(1280, 800);
    window.show();
    pump(50);
    EXPECT_LE(a->minimumSizeHint().height(), 360) << "tab " << tab << ": the panel asks for that much height";
    EXPECT_LE(window.minimumSizeHint().height(), 800) << "tab " << tab << ": two panels make the window that tall";
    EXPECT_LE(window.height(), 800) << "tab " << tab;
    EXPECT_LE(a->minimumSizeHint().width(), 480) << "tab " << tab << ": the panel takes that much of 1280 px";
  }
}

TEST(PanelSession, TheSeedSensorComesBack)
{
  rviz::Config config;
  {
    CalibrationPanel panel;
    panel.collectDataTab()->setConfig(demoSummary());
    auto* seed = child<QComboBox>(panel.collectDataTab(), "seedSensorCombo");
    seed->setCurrentIndex(seed->findData("lidar2d"));
    ASSERT_EQ(seed->currentData().toString(), "lidar2d");
    panel.save(config);
  }
  CalibrationPanel restored;
  restored.load(config);
  restored.collectDataTab()->setConfig(demoSummary());  // what loading the config file does
  EXPECT_EQ(child<QComboBox>(restored.collectDataTab(), "seedSensorCombo")->currentData().toString(), "lidar2d");
  // A config that loads again (Update File) keeps the choice too.
  restored.collectDataTab()->setConfig(demoSummary());
  EXPECT_EQ(child<QComboBox>(restored.collectDataTab(), "seedSensorCombo")->currentData().toString(), "lidar2d");
}

TEST(PanelSession, ReopeningALayoutLeavesItUnchanged)
{
  // RViz asks to save the layout at exit when a panel says its config changed: loading the
  // layout's own config file, reading calibrate's flags and pre-filling from them is no change.
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  const QString config_path = dir.filePath("config.yml");
  QFile(config_path).open(QIODevice::WriteOnly);
  qputenv("ATOM_CONFIG_TOOL", QByteArray::fromStdString(g_fake_config_tool));
  qputenv("FAKE_CONFIG_PATH", config_path.toUtf8());
  rviz::Config config;
  config.mapSetValue("Current Tab", 2);
  config.mapMakeChild("Configuration").mapSetValue("Package", "fake_calibration");
  config.mapMakeChild("Collect Data").mapSetValue("Seed Sensor", "lidar2d");
  CalibrationPanel panel;
  qunsetenv("ATOM_CONFIG_TOOL");
  panel.onInitialize();
  panel.load(config);  // RViz ignores what is said while it loads
  QSignalSpy changed(&panel, &rviz::Panel::configChanged);
  ASSERT_TRUE(waitFor([&]() { return panel.configurationTab()->configPath() == config_path; }, 8000))
      << statusOf(panel.configurationTab());
  ASSERT_TRUE(waitFor([&]() { return panel.calibrationTab()->flagsDone(); }, 15000));
  pump(500);
  EXPECT_EQ(changed.count(), 0) << "the panel marked the layout changed without a user action";
  EXPECT_EQ(child<QComboBox>(panel.collectDataTab(), "seedSensorCombo")->currentData().toString(), "lidar2d");
  panel.setCurrentTab(3);  // the user goes to another tab: that is remembered
  EXPECT_GE(changed.count(), 1);
}

TEST(PanelSession, CollectDataTellsTheCalibrationTabWhatToLeaveOutAndWhetherCoverageSuffices)
{
  // Unticking collections in Collect Data becomes calibrate's -csf exclusion; insufficient
  // coverage is said on the Calibrate button.
  CalibrationPanel panel;
  panel.onInitialize();
  panel.calibrationTab()->startFlags();  // no config loads here: ask for the flags directly
  ASSERT_TRUE(waitFor([&]() { return panel.calibrationTab()->flagsDone(); }, 15000));
  Q_EMIT panel.collectDataTab()->excludedCollectionsChanged({ "007" });
  pump(100);
  EXPECT_TRUE(panel.calibrationTab()->commandLine().contains("!7")) << panel.calibrationTab()->commandLine().toStdString();
  Q_EMIT panel.collectDataTab()->excludedCollectionsChanged({});
  pump(100);
  EXPECT_FALSE(panel.calibrationTab()->commandLine().contains("!7"));
  auto* button = child<QPushButton>(panel.calibrationTab(), "calibrateButton");
  Q_EMIT panel.collectDataTab()->coverageSufficient(false);
  EXPECT_EQ(button->text(), "Calibrate (coverage low)");
  Q_EMIT panel.collectDataTab()->coverageSufficient(true);
  EXPECT_EQ(button->text(), "Calibrate");
}
