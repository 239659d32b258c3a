#pragma once

#include <QWidget>

class QDoubleSpinBox;
class QSlider;

namespace atom_rviz_calibration
{
/**
 * @brief A slider and a spin box showing one value (e.g. a position in metres, an angle in
 * degrees); moving either moves the other.
 *
 * The slider works in integer steps of the spin box's unit (steps_per_unit, e.g. 1000: one step
 * is a millimetre of a value in metres). valueEdited() is emitted for every change that did not
 * come from setValue(), so following a remote value never echoes it back; a value set while the
 * spin box has the keyboard focus is shown once editing ends (unless the user entered one).
 */
class SliderSpinBox : public QWidget
{
  Q_OBJECT
public:
  explicit SliderSpinBox(QWidget* parent = nullptr);

  /**
   * @brief Range [@p minimum, @p maximum] in the spin box's unit, shown with @p decimals and
   * @p suffix (e.g. " m"); the spin box steps by @p single_step, the slider by 1 / @p steps_per_unit.
   */
  void configure(double minimum, double maximum, int decimals, double single_step, const QString& suffix,
                 double steps_per_unit);

  /** @brief Name the children @p prefix + "Slider" and @p prefix + "Spin" (tests and style sheets find them). */
  void setChildNames(const QString& prefix);

  double value() const;
  /** @brief Show @p value without emitting valueEdited() (deferred while the spin box has the focus). */
  void setValue(double value);
  /** @brief True while the user holds the slider's handle. */
  bool isDragging() const;

  QSlider* slider() const { return slider_; }
  QDoubleSpinBox* spinBox() const { return spin_; }

Q_SIGNALS:
  /** @brief The user (or a test) changed the value through the slider or the spin box. */
  void valueEdited(double value);

private:
  int sliderPosition(double value) const;
  void display(double value);

  QSlider* slider_;
  QDoubleSpinBox* spin_;
  double steps_per_unit_ = 1.0;
  double pending_ = 0.0;
  bool has_pending_ = false;
  bool edited_ = false;  // the user entered a value since the focus came
};

}  // namespace atom_rviz_calibration
