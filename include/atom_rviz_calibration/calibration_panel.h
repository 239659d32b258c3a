#pragma once

#include <memory>

#ifndef Q_MOC_RUN
#include <rviz/panel.h>
#endif

namespace Ui
{
class CalibrationPanel;
}

namespace atom_rviz_calibration
{
class ConfigurationTab;
class InitialEstimateTab;
class CollectDataTab;
class CalibrationTab;

/**
 * @brief The "ATOM Calibration" RViz panel: a shell holding one tab per calibration phase.
 *
 * The tabs never know each other: the panel wires their signals (config loaded -> sensor lists;
 * dataset changed -> calibrate's -json and collection range) and stores each tab's settings in
 * its own child of the panel's .rviz config.
 */
class CalibrationPanel : public rviz::Panel
{
  Q_OBJECT
public:
  explicit CalibrationPanel(QWidget* parent = nullptr);
  ~CalibrationPanel() override;

  void onInitialize() override;
  void load(const rviz::Config& config) override;
  void save(rviz::Config config) const override;

  ConfigurationTab* configurationTab() const { return configuration_; }
  InitialEstimateTab* initialEstimateTab() const { return initial_estimate_; }
  CollectDataTab* collectDataTab() const { return collect_data_; }
  CalibrationTab* calibrationTab() const { return calibration_; }
  /** @brief Show tab @p index (0 Configuration … 3 Calibration). */
  void setCurrentTab(int index);
  int currentTab() const;

private:
  std::unique_ptr<Ui::CalibrationPanel> ui_;
  ConfigurationTab* configuration_;
  InitialEstimateTab* initial_estimate_;
  CollectDataTab* collect_data_;
  CalibrationTab* calibration_;
};

}  // namespace atom_rviz_calibration
