#include "atom_rviz_calibration/calibration_panel.h"

#include <QElapsedTimer>
#include <QFrame>
#include <QScrollArea>
#include <QTimer>

#include <pluginlib/class_list_macros.hpp>
#include <ros/console.h>

#include "atom_rviz_calibration/common/dataset_summary.h"
#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/collect_data/collect_data_tab.h"
#include "atom_rviz_calibration/tabs/collect_data/coverage_view.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "atom_rviz_calibration/tabs/initial_estimate/initial_estimate_tab.h"
#include "ui_calibration_panel.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr int kFlagsAtLatestMs = 4000;
}  // namespace

CalibrationPanel::CalibrationPanel(QWidget* parent)
  : rviz::Panel(parent)
  , ui_(std::make_unique<Ui::CalibrationPanel>())
  , configuration_(new ConfigurationTab)
  , initial_estimate_(new InitialEstimateTab)
  , collect_data_(new CollectDataTab)
  , calibration_(new CalibrationTab)
{
  qRegisterMetaType<ConfigSummary>();
  qRegisterMetaType<DatasetSummary>();
  ui_->setupUi(this);
  // Each tab scrolls inside the panel rather than making the window as tall as its content: the
  // panel docks in a 1280x800 window, beside other panels (or a second panel).
  const std::pair<QLayout*, QWidget*> pages[] = { { ui_->configurationPageLayout, configuration_ },
                                                  { ui_->initialEstimatePageLayout, initial_estimate_ },
                                                  { ui_->collectDataPageLayout, collect_data_ },
                                                  { ui_->calibrationPageLayout, calibration_ } };
  for (const auto& page : pages)
  {
    auto* scroll = new QScrollArea;
    scroll->setObjectName(page.second->objectName() + "Scroll");
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
    scroll->setWidget(page.second);
    page.first->addWidget(scroll);
  }

  connect(configuration_, &ConfigurationTab::configLoaded, initial_estimate_, &InitialEstimateTab::setConfig);
  connect(configuration_, &ConfigurationTab::configLoaded, collect_data_, &CollectDataTab::setConfig);
  connect(configuration_, &ConfigurationTab::configLoaded, calibration_, &CalibrationTab::setConfig);
  // calibrate's flags are read once the config has loaded (or the Calibration tab is shown, or
  // after a few seconds): one Python process less competing with RViz's start-up.
  calibration_->deferFlags();
  connect(configuration_, &ConfigurationTab::configLoaded, calibration_, &CalibrationTab::startFlags);
  QTimer::singleShot(kFlagsAtLatestMs, calibration_, &CalibrationTab::startFlags);
  connect(collect_data_, &CollectDataTab::datasetChanged, calibration_, &CalibrationTab::setDataset);
  connect(collect_data_, &CollectDataTab::selectedCollectionChanged, calibration_, &CalibrationTab::setSelectedCollection);
  connect(collect_data_, &CollectDataTab::excludedCollectionsChanged, calibration_,
          &CalibrationTab::setExcludedCollections);
  connect(collect_data_, &CollectDataTab::coverageSufficient, calibration_,
          [this](bool sufficient) { calibration_->setCoverage(sufficient, collect_data_->coverage()->summary()); });
  connect(calibration_, &CalibrationTab::resultsKept, collect_data_, &CollectDataTab::setResultsFile);

  // Start-up milestones in the log (where the time to a usable panel goes).
  auto clock = std::make_shared<QElapsedTimer>();
  clock->start();
  connect(configuration_, &ConfigurationTab::configLoaded, this, [clock](const ConfigSummary& s) {
    ROS_INFO("ATOM Calibration panel: config loaded (%d sensors) %.1f s after the panel was made", s.sensors.size(),
             clock->elapsed() / 1000.0);
  });
  for (BackendLink* link : { initial_estimate_->backend(), collect_data_->backend() })
    connect(link, &BackendLink::availabilityChanged, this, [clock, link](bool up) {
      ROS_INFO("ATOM Calibration panel: %s %s %.1f s after the panel was made", link->nodeName().toStdString().c_str(),
               up ? "available" : "not running", clock->elapsed() / 1000.0);
    });

  connect(configuration_, &ConfigurationTab::settingsChanged, this, &rviz::Panel::configChanged);
  connect(initial_estimate_, &InitialEstimateTab::settingsChanged, this, &rviz::Panel::configChanged);
  connect(collect_data_, &CollectDataTab::settingsChanged, this, &rviz::Panel::configChanged);
  connect(calibration_, &CalibrationTab::settingsChanged, this, &rviz::Panel::configChanged);
  connect(ui_->tabs, &QTabWidget::currentChanged, this, &rviz::Panel::configChanged);
}

CalibrationPanel::~CalibrationPanel() = default;

void CalibrationPanel::onInitialize()
{
  initial_estimate_->initializeRos();
  collect_data_->initializeRos();
  calibration_->initializeRos();
  ROS_INFO("ATOM Calibration panel loaded");
}

void CalibrationPanel::setCurrentTab(int index)
{
  ui_->tabs->setCurrentIndex(index);
}

int CalibrationPanel::currentTab() const
{
  return ui_->tabs->currentIndex();
}

void CalibrationPanel::load(const rviz::Config& config)
{
  rviz::Panel::load(config);
  int tab = 0;
  if (config.mapGetInt("Current Tab", &tab))
    ui_->tabs->setCurrentIndex(tab);
  // Tabs first, Configuration last: loading the config file (async) then feeds the others.
  initial_estimate_->load(config.mapGetChild("Initial Estimate"));
  collect_data_->load(config.mapGetChild("Collect Data"));
  calibration_->load(config.mapGetChild("Calibration"));
  configuration_->load(config.mapGetChild("Configuration"));
}

void CalibrationPanel::save(rviz::Config config) const
{
  rviz::Panel::save(config);
  config.mapSetValue("Current Tab", ui_->tabs->currentIndex());
  configuration_->save(config.mapMakeChild("Configuration"));
  initial_estimate_->save(config.mapMakeChild("Initial Estimate"));
  collect_data_->save(config.mapMakeChild("Collect Data"));
  calibration_->save(config.mapMakeChild("Calibration"));
}

}  // namespace atom_rviz_calibration

PLUGINLIB_EXPORT_CLASS(atom_rviz_calibration::CalibrationPanel, rviz::Panel)
