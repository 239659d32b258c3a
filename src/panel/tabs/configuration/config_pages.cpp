#include "atom_rviz_calibration/tabs/configuration/config_pages.h"

#include "ui_config_general_page.h"
#include "ui_config_pattern_page.h"
#include "ui_config_sensors_page.h"

namespace atom_rviz_calibration
{
ConfigGeneralPage::ConfigGeneralPage(QWidget* parent) : QWidget(parent), ui_(std::make_unique<Ui::ConfigGeneralPage>())
{
  ui_->setupUi(this);
}
ConfigGeneralPage::~ConfigGeneralPage() = default;

ConfigPatternPage::ConfigPatternPage(QWidget* parent) : QWidget(parent), ui_(std::make_unique<Ui::ConfigPatternPage>())
{
  ui_->setupUi(this);
}
ConfigPatternPage::~ConfigPatternPage() = default;

ConfigSensorsPage::ConfigSensorsPage(QWidget* parent) : QWidget(parent), ui_(std::make_unique<Ui::ConfigSensorsPage>())
{
  ui_->setupUi(this);
}
ConfigSensorsPage::~ConfigSensorsPage() = default;

}  // namespace atom_rviz_calibration
