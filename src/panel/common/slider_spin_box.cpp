#include "atom_rviz_calibration/common/slider_spin_box.h"

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QSignalBlocker>
#include <QSlider>

#include <cmath>

namespace atom_rviz_calibration
{
SliderSpinBox::SliderSpinBox(QWidget* parent)
  : QWidget(parent), slider_(new QSlider(Qt::Horizontal, this)), spin_(new QDoubleSpinBox(this))
{
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(6);
  layout->addWidget(slider_, 1);
  layout->addWidget(spin_, 0);
  spin_->setKeyboardTracking(false);
  spin_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
  spin_->setMinimumWidth(96);
  configure(-1.0, 1.0, 3, 0.001, QString(), 1000.0);

  connect(slider_, &QSlider::valueChanged, this, [this](int steps) { spin_->setValue(steps / steps_per_unit_); });
  connect(spin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this](double v) {
    {
      const QSignalBlocker block(slider_);
      slider_->setValue(sliderPosition(v));
    }
    edited_ = true;
    Q_EMIT valueEdited(v);
  });
  // A value shown while the user types in the spin box waits until the typing is done.
  connect(spin_, &QDoubleSpinBox::editingFinished, this, [this]() {
    if (has_pending_ && !edited_)
      display(pending_);
    has_pending_ = false;
    edited_ = false;
  });
}

void SliderSpinBox::configure(double minimum, double maximum, int decimals, double single_step, const QString& suffix,
                              double steps_per_unit)
{
  const QSignalBlocker b1(slider_);
  const QSignalBlocker b2(spin_);
  steps_per_unit_ = steps_per_unit;
  spin_->setDecimals(decimals);
  spin_->setRange(minimum, maximum);
  spin_->setSingleStep(single_step);
  spin_->setSuffix(suffix);
  slider_->setRange(sliderPosition(minimum), sliderPosition(maximum));
  slider_->setPageStep(std::max(1, static_cast<int>(std::lround(100 * single_step * steps_per_unit))));
  slider_->setValue(sliderPosition(spin_->value()));
}

void SliderSpinBox::setChildNames(const QString& prefix)
{
  slider_->setObjectName(prefix + QStringLiteral("Slider"));
  spin_->setObjectName(prefix + QStringLiteral("Spin"));
}

double SliderSpinBox::value() const
{
  return spin_->value();
}

void SliderSpinBox::setValue(double value)
{
  if (spin_->hasFocus())
  {
    pending_ = value;  // never change the text under the cursor
    has_pending_ = true;
    return;
  }
  display(value);
}

void SliderSpinBox::display(double value)
{
  const QSignalBlocker b1(slider_);
  const QSignalBlocker b2(spin_);
  spin_->setValue(value);
  slider_->setValue(sliderPosition(value));
}

bool SliderSpinBox::isDragging() const
{
  return slider_->isSliderDown();
}

int SliderSpinBox::sliderPosition(double value) const
{
  return static_cast<int>(std::lround(value * steps_per_unit_));
}

}  // namespace atom_rviz_calibration
