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
/**
 * @brief The "ATOM Calibration" RViz panel: a shell holding one tab per calibration phase.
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

private:
  std::unique_ptr<Ui::CalibrationPanel> ui_;
};

}  // namespace atom_rviz_calibration
