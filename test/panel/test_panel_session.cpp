// Qt-level tests of the panel as a session: it fits a 1280x800 window docked (twice, too), and
// what the user chose (the LiDAR seed sensor) comes back when RViz reopens the layout.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QDockWidget>
#include <QMainWindow>
#include <QTest>

#include <rviz/config.h>

#include "atom_rviz_calibration/calibration_panel.h"
#include "atom_rviz_calibration/tabs/collect_data/collect_data_tab.h"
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
