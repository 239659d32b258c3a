#pragma once

#include <QWidget>

#include <memory>

namespace Ui
{
class ConfigGeneralPage;
class ConfigPatternPage;
class ConfigSensorsPage;
}  // namespace Ui

namespace atom_rviz_calibration
{
/** @brief The Configuration tab's "General" sub-tab: top-level keys of config.yml. */
class ConfigGeneralPage : public QWidget
{
  Q_OBJECT
public:
  explicit ConfigGeneralPage(QWidget* parent = nullptr);
  ~ConfigGeneralPage() override;
  Ui::ConfigGeneralPage* ui() const { return ui_.get(); }

private:
  std::unique_ptr<Ui::ConfigGeneralPage> ui_;
};

/** @brief The "Calibration Pattern" sub-tab: one pattern of calibration_patterns at a time. */
class ConfigPatternPage : public QWidget
{
  Q_OBJECT
public:
  explicit ConfigPatternPage(QWidget* parent = nullptr);
  ~ConfigPatternPage() override;
  Ui::ConfigPatternPage* ui() const { return ui_.get(); }

private:
  std::unique_ptr<Ui::ConfigPatternPage> ui_;
};

/** @brief The "Sensors" sub-tab: one sensor of sensors at a time. */
class ConfigSensorsPage : public QWidget
{
  Q_OBJECT
public:
  explicit ConfigSensorsPage(QWidget* parent = nullptr);
  ~ConfigSensorsPage() override;
  Ui::ConfigSensorsPage* ui() const { return ui_.get(); }

private:
  std::unique_ptr<Ui::ConfigSensorsPage> ui_;
};

}  // namespace atom_rviz_calibration
