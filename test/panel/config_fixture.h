// The Configuration tab tests' fixture: a config.yml in a temporary package folder, loaded
// through the fake config_tool.
#pragma once

#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

namespace panel_test
{
class ConfigFileTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(dir_.isValid());
    QDir().mkpath(dir_.filePath("fake_calibration/calibration"));
    config_path_ = dir_.filePath("fake_calibration/calibration/config.yml");
    QFile f(config_path_);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("version: 3\n");
  }
  void TearDown() override { qunsetenv("FAKE_CONFIG_TOOL_OLD"); }
  /** A tab on the fake config_tool with config_path_ loaded. */
  void load(atom_rviz_calibration::ConfigurationTab& tab)
  {
    tab.configTool()->setCommand(QString::fromStdString(g_fake_config_tool), {});
    tab.loadPath(config_path_);
    ASSERT_TRUE(waitFor([&]() { return !tab.configPath().isEmpty() && !tab.configTool()->busy(); }, 8000)) << statusOf(&tab);
  }

  QTemporaryDir dir_;
  QString config_path_;
};

}  // namespace panel_test
