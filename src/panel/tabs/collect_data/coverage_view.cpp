#include "atom_rviz_calibration/tabs/collect_data/coverage_view.h"

#include <QGridLayout>
#include <QGroupBox>
#include <QLabel>
#include <QProgressBar>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "atom_rviz_calibration/common/backend_link.h"

namespace atom_rviz_calibration
{
namespace
{
const char* kDofs[6] = { "x", "y", "z", "roll", "pitch", "yaw" };

QString barName(const QString& sensor, int dof)
{
  return QStringLiteral("coverage_%1_%2").arg(sensor, kDofs[dof]);
}

QString barStyle(int percent)
{
  const char* colour = percent >= 100 ? "#2e7d32" : percent >= 50 ? "#e68a00" : "#c62828";
  return QStringLiteral("QProgressBar { border: 1px solid #9e9e9e; border-radius: 2px; text-align: center; "
                        "max-height: 14px; font-size: 8pt; } QProgressBar::chunk { background: %1; }")
      .arg(colour);
}
}  // namespace

QString sigmaText(double sigma, int dof)
{
  if (!std::isfinite(sigma))
    return QStringLiteral("unobservable");
  if (dof < 3)
    return QStringLiteral("%1 mm").arg(sigma * 1000.0, 0, 'g', 3);
  return QStringLiteral("%1°").arg(sigma * 180.0 / M_PI, 0, 'g', 3);
}

CoverageView::CoverageView(QGroupBox* group, QObject* parent)
  : QObject(parent), group_(group), grid_(new QGridLayout), hint_(new QLabel(group)), message_(new QLabel(group))
{
  auto* box = new QVBoxLayout(group_);
  box->setContentsMargins(6, 4, 6, 4);
  box->setSpacing(3);
  grid_->setHorizontalSpacing(4);
  grid_->setVerticalSpacing(2);
  box->addLayout(grid_);
  hint_->setObjectName("coverageHintLabel");
  hint_->setWordWrap(true);
  message_->setObjectName("coverageMessageLabel");
  message_->setWordWrap(true);
  message_->setStyleSheet("color: #616161;");
  box->addWidget(hint_);
  box->addWidget(message_);
  message_->setText(QStringLiteral("No coverage yet: collect_data publishes %1 after each save.").arg(kTopic));
  group_->setToolTip("How well the saved collections determine each sensor's pose, per degree of freedom: "
                     "100 % when its σ reaches the target σ.");
}

void CoverageView::initializeRos()
{
  if (queue_)
    return;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  sub_ = nh_.subscribe(kTopic, 2, &CoverageView::onMessage, this);
}

void CoverageView::onMessage(const CoverageConstPtr& msg)
{
  apply(*msg);
}

void CoverageView::rebuild(const QStringList& sensors)
{
  while (QLayoutItem* item = grid_->takeAt(0))
  {
    delete item->widget();
    delete item;
  }
  sensors_ = sensors;
  for (int d = 0; d < 6; ++d)
  {
    auto* head = new QLabel(kDofs[d], group_);
    head->setAlignment(Qt::AlignCenter);
    grid_->addWidget(head, 0, d + 1);
    grid_->setColumnStretch(d + 1, 1);
  }
  for (int s = 0; s < sensors.size(); ++s)
  {
    grid_->addWidget(new QLabel(sensors[s], group_), s + 1, 0);
    for (int d = 0; d < 6; ++d)
    {
      auto* bar = new QProgressBar(group_);
      bar->setObjectName(barName(sensors[s], d));
      bar->setRange(0, 100);
      bar->setFormat("%p%");
      bar->setMinimumWidth(36);
      grid_->addWidget(bar, s + 1, d + 1);
    }
  }
}

void CoverageView::apply(const Coverage& m)
{
  QStringList sensors;
  for (const std::string& s : m.sensors)
    sensors << QString::fromStdString(s);
  if (sensors != sensors_)
    rebuild(sensors);
  for (int s = 0; s < sensors.size(); ++s)
    for (int d = 0; d < 6; ++d)
    {
      const size_t i = static_cast<size_t>(6 * s + d);
      const double pct = i < m.percent.size() && std::isfinite(m.percent[i]) ? m.percent[i] : 0.0;
      const double sigma = i < m.sigma.size() ? m.sigma[i] : std::nan("");
      const double target = static_cast<size_t>(d) < m.target_sigma.size() ? m.target_sigma[d] : std::nan("");
      auto* bar = group_->findChild<QProgressBar*>(barName(sensors[s], d));
      const int value = static_cast<int>(std::floor(std::max(0.0, std::min(100.0, pct))));
      bar->setValue(value);
      bar->setStyleSheet(barStyle(value));
      bar->setToolTip(QStringLiteral("%1 %2: σ %3, target %4").arg(sensors[s], kDofs[d], sigmaText(sigma, d), sigmaText(target, d)));
    }
  const QString hint = QString::fromStdString(m.hint);
  hint_->setText(m.sufficient ? QStringLiteral("<span style='color:#2e7d32'>✓ Coverage is sufficient: every degree "
                                               "of freedom reaches its target.</span>")
                              : hint.isEmpty() ? QString()
                                               : QStringLiteral("<b>Next:</b> %1").arg(hint.toHtmlEscaped()));
  message_->setText(QStringLiteral("%1 collection(s): %2").arg(m.n_collections).arg(QString::fromStdString(m.message)));
  summary_ = QString::fromStdString(m.message);
  const bool was_received = received_, was = sufficient_;
  received_ = true;
  sufficient_ = m.sufficient;
  if (!was_received || was != sufficient_)
    Q_EMIT coverageSufficient(sufficient_);
}

int CoverageView::percent(const QString& sensor, int dof) const
{
  auto* bar = group_->findChild<QProgressBar*>(barName(sensor, dof));
  return bar ? bar->value() : -1;
}

}  // namespace atom_rviz_calibration
