#pragma once

#include <QMap>
#include <QStringList>
#include <QVector>
#include <QWidget>

class QLabel;

namespace QtCharts
{
class QChart;
class QChartView;
class QLineSeries;
class QLogValueAxis;
class QValueAxis;
}  // namespace QtCharts

namespace atom_rviz_calibration
{
/**
 * @brief Live plots of one calibrate run: total error, and per-sensor RMS residual, against the
 * solver iteration (log-scale y; pixels on the left axis, metres on the right; the legend is a
 * label under the plot that wraps to the panel's width).
 */
class ProgressCharts : public QWidget
{
  Q_OBJECT
public:
  explicit ProgressCharts(QWidget* parent = nullptr);
  ~ProgressCharts() override;

  /** @brief Forget every point (a new run starts). */
  void reset();

  /**
   * @brief Add one iteration.
   * @param total_error sum of squared weighted residuals (dimensionless)
   * @param rms per-sensor RMS in that sensor's @p units ("px" or "m"), same order as @p names
   */
  void addIteration(int iteration, double total_error, const QStringList& names, const QVector<double>& rms,
                    const QStringList& units);

  /**
   * @brief A modest preferred size: a chart view would ask for its scene's size (up to two
   * thirds of the screen), which would widen RViz's panel dock when the plots first show.
   */
  QSize sizeHint() const override { return QSize(320, 300); }

  /** @brief Number of points in the total-error series (tests). */
  int pointCount() const;
  /** @brief Number of per-sensor series (tests). */
  int sensorSeriesCount() const { return sensor_series_.size(); }
  /** @brief The pixel (left) and metre (right) axes of the per-sensor chart (tests). */
  const QtCharts::QLogValueAxis* pixelAxis() const { return px_axis_; }
  const QtCharts::QLogValueAxis* metreAxis() const { return m_axis_; }
  /** @brief How many labelled ticks @p axis shows over its range (a log axis labels the powers of its base). */
  static int labelledTicks(const QtCharts::QLogValueAxis* axis);

private:
  struct Range
  {
    double lo = 0, hi = 0;
    bool any = false;
    void add(double v);
  };
  static void fitLogAxis(QtCharts::QLogValueAxis* axis, const Range& r);
  void updateLegend();

  QtCharts::QChartView* total_view_;
  QtCharts::QChartView* sensor_view_;
  QtCharts::QLineSeries* total_series_;
  QtCharts::QValueAxis* total_x_;
  QtCharts::QLogValueAxis* total_y_;
  QtCharts::QValueAxis* sensor_x_;
  QtCharts::QLogValueAxis* px_axis_;
  QtCharts::QLogValueAxis* m_axis_;
  QMap<QString, QtCharts::QLineSeries*> sensor_series_;
  QLabel* legend_;  ///< below the chart: wraps instead of being clipped
  Range total_range_, px_range_, m_range_;
  int max_iteration_ = 0;
};

}  // namespace atom_rviz_calibration
