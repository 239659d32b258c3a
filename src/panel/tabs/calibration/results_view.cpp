#include "atom_rviz_calibration/tabs/calibration/results_view.h"

#include <QFile>
#include <QHeaderView>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QTableWidget>
#include <QTabWidget>
#include <QVBoxLayout>

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/tabs/calibration/progress_charts.h"

namespace atom_rviz_calibration
{
namespace
{
QString formatRms(double rms, const QString& units)
{
  if (units == "m")
    return QStringLiteral("%1 mm").arg(rms * 1000.0, 0, 'f', 2);
  return QStringLiteral("%1 %2").arg(rms, 0, 'f', 3).arg(units.isEmpty() ? "" : units);
}

QString pair(const QJsonValue& a, const QJsonValue& b, int da, int db)
{
  if (a.isNull() || a.isUndefined() || b.isNull() || b.isUndefined())
    return QStringLiteral("–");
  return QStringLiteral("%1 / %2").arg(a.toDouble(), 0, 'f', da).arg(b.toDouble(), 0, 'f', db);
}

QWidget* page(QTabWidget* tabs, const char* name)
{
  return tabs->findChild<QWidget*>(name);
}
}  // namespace

ResultsView::ResultsView(QTabWidget* tabs, QWidget* charts_host, QTableWidget* table, QLabel* summary, QObject* parent)
  : QObject(parent), tabs_(tabs), table_(table), summary_(summary), charts_(new ProgressCharts(charts_host))
{
  auto* layout = new QVBoxLayout(charts_host);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(charts_);
  auto* header = table_->horizontalHeader();
  header->setSectionResizeMode(0, QHeaderView::Stretch);
  for (int c = 1; c < 4; ++c)
    header->setSectionResizeMode(c, QHeaderView::ResizeToContents);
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
  table_->setRowCount(0);
  summary_->setText("Running…");
  charts_->reset();
  last_iteration_ = -1;
  tabs_->setCurrentWidget(page(tabs_, "progressPage"));
}

void ResultsView::showNoResults(const QString& why)
{
  summary_->setText(QStringLiteral("No results: %1").arg(why));
}

void ResultsView::loadResults(const QString& results_file)
{
  QFile f(results_file);
  if (results_file.isEmpty() || !f.open(QIODevice::ReadOnly))
  {
    summary_->setText("No results file was written (" + results_file + ").");
    tabs_->setCurrentWidget(page(tabs_, "outputPage"));
    return;
  }
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &err);
  if (err.error != QJsonParseError::NoError || !doc.isObject())
  {
    summary_->setText(QStringLiteral("The results file is not valid JSON: %1").arg(err.errorString()));
    return;
  }
  const QJsonObject root = doc.object();
  const QJsonObject sensors = root.value("sensors").toObject();
  table_->setRowCount(0);
  for (auto it = sensors.begin(); it != sensors.end(); ++it)
  {
    const QJsonObject s = it.value().toObject();
    const int r = table_->rowCount();
    table_->insertRow(r);
    const QString modality = s.value("modality").toString();
    auto* name = new QTableWidgetItem(modality.isEmpty() ? it.key() : QStringLiteral("%1 (%2)").arg(it.key(), modality));
    name->setToolTip(QStringLiteral("%1 residuals").arg(s.value("n_residuals").toInt()));
    table_->setItem(r, 0, name);
    table_->setItem(r, 1, new QTableWidgetItem(formatRms(s.value("rms").toDouble(), s.value("units").toString())));
    table_->setItem(r, 2, new QTableWidgetItem(pair(s.value("sigma_translation_mm"), s.value("sigma_rotation_deg"), 2, 3)));
    table_->setItem(r, 3, new QTableWidgetItem(pair(s.value("error_translation_mm"), s.value("error_rotation_deg"), 2, 3)));
    for (int c = 1; c < 4; ++c)
      table_->item(r, c)->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  }
  const QJsonObject outputs = root.value("outputs").toObject();
  QString summary = QStringLiteral("<b>%1</b> after %2 iterations, %3 s. %4")
                        .arg(root.value("status").toString("done").toHtmlEscaped())
                        .arg(root.value("iterations").toInt())
                        .arg(root.value("elapsed").toDouble(), 0, 'f', 1)
                        .arg(root.value("message").toString().toHtmlEscaped());
  for (const QString& key : { QStringLiteral("urdf"), QStringLiteral("json") })
    if (!outputs.value(key).toString().isEmpty())
      summary += QStringLiteral("<br>%1: %2").arg(key.toUpper(), outputs.value(key).toString().toHtmlEscaped());
  summary_->setText(summary);
  tabs_->setCurrentWidget(page(tabs_, "resultsPage"));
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
                        status == "failed");
}

}  // namespace atom_rviz_calibration
