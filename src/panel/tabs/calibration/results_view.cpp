#include "atom_rviz_calibration/tabs/calibration/results_view.h"

#include <QFile>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QRegularExpression>
#include <QTableWidget>
#include <QTabWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/tabs/calibration/progress_charts.h"
#include "atom_rviz_calibration/tabs/calibration/sensor_quality.h"

namespace atom_rviz_calibration
{
namespace
{
const QColor kAmber(0xe6, 0x8a, 0x00);
const QColor kRed(0xc6, 0x28, 0x28);
const QColor kGrey(0x75, 0x75, 0x75);

/** A length or pixel figure: metres are shown in mm. */
QString measure(double v, const QString& units, int decimals = 3)
{
  if (std::isnan(v))
    return QStringLiteral("–");
  if (units == "m")
    return QStringLiteral("%1 mm").arg(v * 1000.0, 0, 'f', decimals - 1);
  return QStringLiteral("%1 %2").arg(v, 0, 'f', decimals).arg(units).trimmed();
}

QString pair(double a, double b, int da, int db)
{
  if (std::isnan(a) || std::isnan(b))
    return QStringLiteral("–");
  return QStringLiteral("%1 / %2").arg(a, 0, 'f', da).arg(b, 0, 'f', db);
}

QString sigmaText(double n)
{
  return std::isnan(n) ? QStringLiteral("?σ") : QStringLiteral("%1σ").arg(n, 0, 'f', n < 10 ? 1 : 0);
}

QWidget* page(QTabWidget* tabs, const char* name)
{
  return tabs->findChild<QWidget*>(name);
}

QListWidgetItem* issue(QListWidget* list, const QString& text, const QColor& colour, const QString& kind)
{
  auto* item = new QListWidgetItem(text, list);
  item->setForeground(colour);
  item->setData(Qt::UserRole, kind);
  item->setToolTip(text);
  return item;
}
}  // namespace

QString verdictColour(Verdict v)
{
  switch (v)
  {
    case Verdict::Converged:
      return QStringLiteral("#2e7d32");
    case Verdict::ConvergedWithOutliers:
      return QStringLiteral("#e68a00");
    case Verdict::Failed:
      return QStringLiteral("#c62828");
    case Verdict::Stopped:
    case Verdict::Unknown:
      break;
  }
  return QStringLiteral("#757575");
}

ResultsView::ResultsView(const ResultsWidgets& widgets, QObject* parent)
  : QObject(parent), w_(widgets), charts_(new ProgressCharts(widgets.charts_host))
{
  auto* layout = new QVBoxLayout(w_.charts_host);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(charts_);
  auto* header = w_.table->horizontalHeader();
  for (int c = 0; c < w_.table->columnCount(); ++c)
    header->setSectionResizeMode(c, QHeaderView::ResizeToContents);
  header->setStretchLastSection(true);
  // The name wraps (name, modality, rejections) so that every number fits the docked panel.
  header->setSectionResizeMode(0, QHeaderView::Interactive);
  header->resizeSection(0, 118);
  w_.table->setWordWrap(true);
  w_.table->setTextElideMode(Qt::ElideNone);
  header->moveSection(5, 1);  // the verdict right after the sensor's name, where it is seen first
  QFont compact = w_.table->font();
  if (compact.pointSizeF() > 0)
    compact.setPointSizeF(std::max(7.0, compact.pointSizeF() - 1.5));
  else
    compact.setPixelSize(std::max(9, compact.pixelSize() - 2));
  w_.table->setFont(compact);
  header->setFont(compact);
  w_.table->horizontalHeaderItem(1)->setToolTip(
      "Residual RMS. Cameras: per point (OpenCV's reprojection error, sqrt(mean(dx² + dy²))) / per coordinate "
      "(per point / √2). LiDAR: per point, along the beam (both the same).");
  w_.table->horizontalHeaderItem(2)->setToolTip(
      "Each sensor's noise σ as estimated from its residuals (the configured -rgb_sigma / -lidar_sigma in brackets). "
      "The weights and the σ of the poses use the estimate.");
  w_.table->horizontalHeaderItem(3)->setToolTip("1-σ uncertainty of the calibrated pose: translation (mm) / rotation (°)");
  w_.table->horizontalHeaderItem(4)->setToolTip(
      "Error against the ground truth (-gt): translation (mm) / rotation (°); – without -gt");
  w_.table->horizontalHeaderItem(5)->setToolTip(
      QStringLiteral("Quality of each sensor's result: the normalised residual (RMS per coordinate / configured noise σ; "
                     "green ≤ %1, amber ≤ %2) and the pose σ (green ≤ %3 mm and ≤ %4°, amber ≤ %5 mm and ≤ %6°); the "
                     "worse decides. Hover a cell for its numbers.")
          .arg(QualityThresholds::kResidualGood)
          .arg(QualityThresholds::kResidualFair)
          .arg(QualityThresholds::kSigmaTGoodMm)
          .arg(QualityThresholds::kSigmaRGoodDeg)
          .arg(QualityThresholds::kSigmaTFairMm)
          .arg(QualityThresholds::kSigmaRFairDeg));
  w_.verdict->setTextFormat(Qt::RichText);
  w_.summary->setTextFormat(Qt::RichText);
  w_.summary->setTextInteractionFlags(Qt::TextSelectableByMouse | Qt::LinksAccessibleByMouse);
  w_.summary->setOpenExternalLinks(false);
  connect(w_.summary, &QLabel::linkActivated, this, [this](const QString& link) {
    if (link.startsWith(QLatin1String("max-iterations:")))
      Q_EMIT raiseIterations(link.section(QLatin1Char(':'), 1).toInt());
  });
}

void ResultsView::initializeRos()
{
  if (ros_ready_)
    return;
  ros_ready_ = true;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  progress_sub_ = nh_.subscribe("/calibrate/progress", 100, &ResultsView::onProgress, this);
}

void ResultsView::reset()
{
  w_.table->setRowCount(0);
  w_.issues->clear();
  w_.verdict->clear();
  summary_html_ = "Running…";
  w_.summary->setText(summary_html_);
  charts_->reset();
  last_iteration_ = -1;
  w_.tabs->setCurrentWidget(page(w_.tabs, "progressPage"));
}

void ResultsView::showNoResults(const QString& why)
{
  summary_html_ = QStringLiteral("No results: %1").arg(why.toHtmlEscaped());
  w_.summary->setText(summary_html_);
}

CalibrationResults ResultsView::loadResults(const QString& results_file)
{
  QFile f(results_file);
  if (results_file.isEmpty() || !f.open(QIODevice::ReadOnly))
  {
    CalibrationResults none;
    none.error = QStringLiteral("no results file was written (%1)").arg(results_file);
    summary_html_ = QStringLiteral("No results file was written (%1).").arg(results_file.toHtmlEscaped());
    w_.summary->setText(summary_html_);
    w_.tabs->setCurrentWidget(page(w_.tabs, "outputPage"));
    return none;
  }
  const CalibrationResults r = parseResults(f.readAll());
  if (!r.ok)
  {
    summary_html_ = QStringLiteral("The results file %1 is %2").arg(results_file.toHtmlEscaped(), r.error.toHtmlEscaped());
    w_.summary->setText(summary_html_);
    return r;
  }
  showResults(r);
  w_.tabs->setCurrentWidget(page(w_.tabs, "resultsPage"));
  return r;
}

void ResultsView::showVerdict(Verdict v, const QString& status_text)
{
  const QString colour = verdictColour(v);
  // The status as calibrate words it (it lists the outlier collections); bold only for a clean result.
  const QString status = (status_text.isEmpty() ? verdictWords(v) : status_text).toHtmlEscaped();
  const QString symbol = v == Verdict::Converged               ? "✓"
                         : v == Verdict::ConvergedWithOutliers ? "⚠"
                         : v == Verdict::Stopped               ? "■"
                                                               : "✗";
  QString verdict = QStringLiteral("<span style=\"color:%1\">%2 %3</span>")
                        .arg(colour, symbol, v == Verdict::Converged ? "<b>" + status + "</b>" : status);
  if (v == Verdict::ConvergedWithOutliers)
    verdict += QStringLiteral("<br><span style=\"color:%1\">Gross residuals remain (calibrate exit code 3): do not use "
                              "this result as is — leave the named collections out (-csf '!N') or collect them again.</span>")
                   .arg(colour);
  w_.verdict->setText(verdict);
}

void ResultsView::showResults(const CalibrationResults& r)
{
  showVerdict(r.verdict, r.status);

  summary_html_ = QStringLiteral("%1 iterations, %2 s. %3")
                      .arg(r.iterations)
                      .arg(r.elapsed, 0, 'f', 1)
                      .arg(r.message.toHtmlEscaped());
  static const QRegularExpression not_converged(QStringLiteral("did not converge in (\\d+) iterations"));
  const QRegularExpressionMatch m = not_converged.match(r.message);
  if (m.hasMatch())
  {
    const int more = std::max(2 * m.captured(1).toInt(), 10);
    summary_html_ += QStringLiteral("<br><span style=\"color:#e68a00\">The solver stopped at its iteration limit (-mi). "
                                    "Raise -mi (Solver → Max iterations) and run again: </span>"
                                    "<a href=\"max-iterations:%1\">set -mi to %1</a>.")
                         .arg(more);
  }
  if (r.noise_estimation == "estimated")
    summary_html_ += " Noise estimated per sensor from its residuals.";
  for (auto it = r.output_errors.begin(); it != r.output_errors.end(); ++it)
    summary_html_ += QStringLiteral("<br><span style=\"color:#c62828\">%1 not written: %2</span>")
                         .arg(it.key().toUpper(), it.value().toHtmlEscaped());
  if (!r.output_json.isEmpty())
    summary_html_ += QStringLiteral("<br>JSON: %1").arg(r.output_json.toHtmlEscaped());
  w_.summary->setText(summary_html_);
  fillTable(r);
  fillIssues(r);
}

void ResultsView::showOutputNote(const QString& text, bool warn)
{
  w_.summary->setText(summary_html_ + QStringLiteral("<br><span style=\"color:%1\">%2</span>")
                                          .arg(warn ? QStringLiteral("#e68a00") : QStringLiteral("#2e7d32"), text.toHtmlEscaped()));
}

void ResultsView::fillTable(const CalibrationResults& r)
{
  QTableWidget* t = w_.table;
  t->setRowCount(0);
  const bool errors = r.hasErrors();
  for (const SensorResult& s : r.sensors)
  {
    const int row = t->rowCount();
    t->insertRow(row);
    QString name = s.modality.isEmpty() ? s.name : QStringLiteral("%1 (%2)").arg(s.name, s.modality);
    if (s.anchored)
      name += QStringLiteral(" · anchored");
    if (s.n_rejected > 0)
      name += QStringLiteral(" · %1 rejected").arg(s.n_rejected);
    auto* item = new QTableWidgetItem(name);
    item->setToolTip(QStringLiteral("%1 residuals%2%3")
                         .arg(s.n_residuals)
                         .arg(s.n_detections >= 0 ? QStringLiteral(", %1 detections").arg(s.n_detections) : QString())
                         .arg(s.n_rejected > 0 ? QStringLiteral(", %1 rejected as outliers").arg(s.n_rejected) : QString()));
    if (s.n_rejected > 0)
      item->setForeground(kAmber);
    t->setItem(row, 0, item);

    const bool camera = s.units == "px";
    QString rms;
    if (camera)
      rms = QStringLiteral("%1 / %2 px")
                .arg(std::isnan(s.rms_per_point) ? QStringLiteral("–") : QString::number(s.rms_per_point, 'f', 3))
                .arg(s.rms_per_coordinate, 0, 'f', 3);
    else
      rms = measure(std::isnan(s.rms_per_point) ? s.rms_per_coordinate : s.rms_per_point, s.units);
    auto* rms_item = new QTableWidgetItem(rms);
    rms_item->setToolTip(camera ? QStringLiteral("per point %1 (OpenCV's reprojection error) / per coordinate %2")
                                      .arg(measure(s.rms_per_point, s.units), measure(s.rms_per_coordinate, s.units))
                                : QStringLiteral("per point, along the beam: %1").arg(measure(s.rms_per_coordinate, s.units)));
    t->setItem(row, 1, rms_item);

    QString noise = QStringLiteral("%1 (%2)").arg(measure(s.noise_estimated, s.units),
                                                    std::isnan(s.noise_configured) ? QStringLiteral("–")
                                                    : s.units == "m" ? QString::number(s.noise_configured * 1000.0, 'g', 3)
                                                                     : QString::number(s.noise_configured, 'g', 3));
    auto* noise_item = new QTableWidgetItem(noise);
    noise_item->setToolTip(QStringLiteral("estimated %1, configured %2")
                               .arg(measure(s.noise_estimated, s.units), measure(s.noise_configured, s.units)));
    t->setItem(row, 2, noise_item);
    t->setItem(row, 3, new QTableWidgetItem(pair(s.sigma_t_mm, s.sigma_r_deg, 2, 3)));
    auto* error = new QTableWidgetItem(pair(s.error_t_mm, s.error_r_deg, 2, 3));
    if (!errors)
      error->setToolTip("No ground truth: pass -gt (a true URDF or ground_truth.json) to see the error");
    t->setItem(row, 4, error);
    const SensorQuality q = sensorQuality(s);
    auto* quality = new QTableWidgetItem(q.text);
    quality->setForeground(QColor(qualityColour(q.level)));
    quality->setToolTip(q.reason);
    quality->setData(Qt::UserRole, static_cast<int>(q.level));
    t->setItem(row, 5, quality);
    for (int c = 1; c < t->columnCount(); ++c)
      t->item(row, c)->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  }
  t->resizeRowsToContents();
}

void ResultsView::fillIssues(const CalibrationResults& r)
{
  QListWidget* list = w_.issues;
  list->clear();
  for (const DetectionResult& d : r.rejected)
    issue(list,
          QStringLiteral("✗ rejected: collection %1, %2 — %3 (RMS %4, round %5)%6")
              .arg(d.collection, d.sensor, sigmaText(d.normalised_rms), measure(d.rms, d.units))
              .arg(d.round)
              .arg(d.reason.isEmpty() ? QString() : QStringLiteral(": ") + d.reason),
          kRed, "rejected");
  for (const DetectionResult& d : r.outliers)
    issue(list,
          QStringLiteral("%1 outlier: collection %2, %3 — %4 (RMS %5)%6")
              .arg(d.gross ? "⚠" : "·", d.collection, d.sensor, sigmaText(d.normalised_rms), measure(d.rms, d.units),
                   d.gross ? QStringLiteral(": gross, kept in the result") : QStringLiteral(": above 3σ, within the threshold")),
          d.gross ? kAmber : kGrey, d.gross ? "gross" : "outlier");
  for (auto it = r.dropped.begin(); it != r.dropped.end(); ++it)
    issue(list, QStringLiteral("– dropped: collection %1 — %2").arg(it.key(), it.value()), kGrey, "dropped");
  if (list->count() == 0)
    issue(list, "None: no detection rejected, no outlier, no collection left out.", kGrey, "none");
}

void ResultsView::onProgress(const OptimizationProgressConstPtr& msg)
{
  const int iteration = static_cast<int>(msg->iteration);
  if (msg->status == "starting" || iteration < last_iteration_)
    charts_->reset();  // a new run
  last_iteration_ = iteration;
  QStringList names, units;
  QVector<double> rms;
  for (size_t i = 0; i < msg->sensor_names.size(); ++i)
  {
    names << QString::fromStdString(msg->sensor_names[i]);
    rms << (i < msg->sensor_rms.size() ? msg->sensor_rms[i] : 0.0);
    units << (i < msg->sensor_units.size() ? QString::fromStdString(msg->sensor_units[i]) : QString());
  }
  charts_->addIteration(iteration, msg->total_error, names, rms, units);
  const QString status = QString::fromStdString(msg->status);
  const QString line = QStringLiteral("%1 — iteration %2, total error %3, %4 s")
                           .arg(status)
                           .arg(iteration)
                           .arg(msg->total_error, 0, 'g', 4)
                           .arg(msg->elapsed, 0, 'f', 1);
  Q_EMIT progressStatus(msg->message.empty() ? line : line + " — " + QString::fromStdString(msg->message),
                        status == "failed" || status.startsWith("converged with outliers"));
}

}  // namespace atom_rviz_calibration
