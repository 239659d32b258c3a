#include "atom_rviz_calibration/tabs/calibration/progress_charts.h"

#include <QGraphicsLayout>
#include <QLabel>
#include <QVBoxLayout>
#include <QtCharts/QChart>
#include <QtCharts/QChartView>
#include <QtCharts/QLineSeries>
#include <QtCharts/QLogValueAxis>
#include <QtCharts/QValueAxis>

#include <algorithm>
#include <cmath>

using namespace QtCharts;

namespace atom_rviz_calibration
{
namespace
{
QChart* makeChart(const QString& title)
{
  auto* chart = new QChart;
  chart->setTitle(title);
  QFont f = chart->titleFont();
  f.setPointSizeF(std::max(7.0, f.pointSizeF() - 1));
  f.setBold(true);
  chart->setTitleFont(f);
  chart->setMargins(QMargins(2, 2, 2, 2));
  chart->layout()->setContentsMargins(0, 0, 0, 0);
  chart->setBackgroundRoundness(0);
  chart->legend()->setAlignment(Qt::AlignBottom);
  QFont lf = chart->legend()->font();
  lf.setPointSizeF(std::max(7.0, lf.pointSizeF() - 1));
  chart->legend()->setFont(lf);
  return chart;
}

template <class Axis>
Axis* styledAxis(Axis* axis, const QString& title)
{
  axis->setTitleText(title);
  QFont f = axis->labelsFont();
  f.setPointSizeF(std::max(7.0, f.pointSizeF() - 1));
  axis->setLabelsFont(f);
  axis->setTitleFont(f);
  return axis;
}
}  // namespace

void ProgressCharts::Range::add(double v)
{
  if (!(v > 0) || !std::isfinite(v))
    return;  // a log axis cannot show zero or negatives
  lo = any ? std::min(lo, v) : v;
  hi = any ? std::max(hi, v) : v;
  any = true;
}

ProgressCharts::ProgressCharts(QWidget* parent) : QWidget(parent)
{
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(2);

  QChart* total = makeChart("Total error per iteration");
  total->legend()->hide();
  total_series_ = new QLineSeries;
  total_series_->setName("total error");
  total->addSeries(total_series_);
  total_x_ = styledAxis(new QValueAxis, QString());
  total_x_->setLabelFormat("%d");
  total_x_->setTickCount(6);
  total_y_ = styledAxis(new QLogValueAxis, "Σ r²");
  total_y_->setLabelFormat("%.3g");
  total->addAxis(total_x_, Qt::AlignBottom);
  total->addAxis(total_y_, Qt::AlignLeft);
  total_series_->attachAxis(total_x_);
  total_series_->attachAxis(total_y_);
  total_view_ = new QChartView(total, this);
  total_view_->setRenderHint(QPainter::Antialiasing);
  total_view_->setMinimumHeight(110);

  QChart* sensors = makeChart("Per-sensor RMS residual per iteration");
  sensors->legend()->hide();  // the legend below wraps to the panel's width instead of being clipped
  sensor_x_ = styledAxis(new QValueAxis, QString());  // the titles say "per iteration": room for labels
  sensor_x_->setLabelFormat("%d");
  sensor_x_->setTickCount(6);
  px_axis_ = styledAxis(new QLogValueAxis, "px");
  px_axis_->setLabelFormat("%.3g");
  m_axis_ = styledAxis(new QLogValueAxis, "m");
  m_axis_->setLabelFormat("%.3g");
  sensors->addAxis(sensor_x_, Qt::AlignBottom);
  sensors->addAxis(px_axis_, Qt::AlignLeft);
  sensors->addAxis(m_axis_, Qt::AlignRight);
  sensor_view_ = new QChartView(sensors, this);
  sensor_view_->setRenderHint(QPainter::Antialiasing);
  sensor_view_->setMinimumHeight(150);

  legend_ = new QLabel(this);
  legend_->setObjectName("sensorLegend");
  legend_->setWordWrap(true);
  legend_->setTextFormat(Qt::RichText);
  QFont lf = legend_->font();
  lf.setPointSizeF(std::max(7.0, lf.pointSizeF() - 1));
  legend_->setFont(lf);

  layout->addWidget(total_view_, 2);
  layout->addWidget(sensor_view_, 3);
  layout->addWidget(legend_, 0);
  reset();
}

ProgressCharts::~ProgressCharts() = default;

void ProgressCharts::reset()
{
  total_series_->clear();
  for (QLineSeries* s : sensor_series_)
  {
    sensor_view_->chart()->removeSeries(s);
    delete s;
  }
  sensor_series_.clear();
  total_range_ = px_range_ = m_range_ = Range();
  max_iteration_ = 0;
  total_x_->setRange(0, 10);
  sensor_x_->setRange(0, 10);
  total_y_->setRange(0.1, 10);
  px_axis_->setRange(0.1, 10);
  m_axis_->setRange(0.001, 0.1);
  px_axis_->setVisible(false);
  m_axis_->setVisible(false);
  legend_->clear();
  legend_->hide();
}

void ProgressCharts::fitLogAxis(QLogValueAxis* axis, const Range& r)
{
  if (!r.any)
    return;
  // Whole decades, so the log axis always shows labelled ticks; a log axis labels only powers of
  // its base, so a range of one decade gets three ticks per decade (1, 2.15, 4.64, 10).
  const double lo = std::pow(10.0, std::floor(std::log10(r.lo)));
  double hi = std::pow(10.0, std::ceil(std::log10(r.hi)));
  if (hi <= lo)
    hi = lo * 10;
  const double decades = std::log10(hi / lo);
  axis->setBase(decades >= 2.0 - 1e-9 ? 10.0 : std::pow(10.0, 1.0 / 3.0));
  axis->setRange(lo, hi);
}

int ProgressCharts::labelledTicks(const QLogValueAxis* axis)
{
  const double base = axis->base();
  const double lo = axis->min(), hi = axis->max();
  int n = 0;
  for (int k = static_cast<int>(std::floor(std::log(lo) / std::log(base))) - 1;
       k <= static_cast<int>(std::ceil(std::log(hi) / std::log(base))) + 1; ++k)
  {
    const double v = std::pow(base, k);
    if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9))
      ++n;
  }
  return n;
}

void ProgressCharts::updateLegend()
{
  QStringList items;
  for (auto it = sensor_series_.begin(); it != sensor_series_.end(); ++it)
    items << QStringLiteral("<span style=\"color:%1\">■</span>&nbsp;%2").arg(it.value()->color().name(), it.value()->name().toHtmlEscaped());
  legend_->setText(items.join(QStringLiteral(" &nbsp; ")));
  legend_->setVisible(!items.isEmpty());
}

void ProgressCharts::addIteration(int iteration, double total_error, const QStringList& names,
                                  const QVector<double>& rms, const QStringList& units)
{
  max_iteration_ = std::max(max_iteration_, iteration);
  const int x_max = std::max(10, (max_iteration_ + 4) / 5 * 5);  // round up to a multiple of 5
  total_x_->setRange(0, x_max);
  sensor_x_->setRange(0, x_max);
  if (total_error > 0 && std::isfinite(total_error))
  {
    total_series_->append(iteration, total_error);
    total_range_.add(total_error);
    fitLogAxis(total_y_, total_range_);
  }
  for (int i = 0; i < names.size() && i < rms.size(); ++i)
  {
    const bool metres = units.value(i) == "m";
    QLineSeries* s = sensor_series_.value(names[i]);
    if (!s)
    {
      s = new QLineSeries;
      s->setName(QStringLiteral("%1 [%2]").arg(names[i], metres ? "m" : "px"));
      sensor_view_->chart()->addSeries(s);
      s->attachAxis(sensor_x_);
      s->attachAxis(metres ? m_axis_ : px_axis_);
      (metres ? m_axis_ : px_axis_)->setVisible(true);
      sensor_series_.insert(names[i], s);
      updateLegend();
    }
    if (rms[i] > 0 && std::isfinite(rms[i]))
    {
      s->append(iteration, rms[i]);
      (metres ? m_range_ : px_range_).add(rms[i]);
    }
  }
  fitLogAxis(px_axis_, px_range_);
  fitLogAxis(m_axis_, m_range_);
}

int ProgressCharts::pointCount() const
{
  return total_series_->count();
}

}  // namespace atom_rviz_calibration
