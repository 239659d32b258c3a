#include "atom_rviz_calibration/tabs/configuration/printable_target.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonObject>
#include <QLabel>
#include <QPushButton>
#include <QStringList>
#include <QUrl>

#include "atom_rviz_calibration/common/tool_client.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr int kTargetTimeoutMs = 60000;  // rendering a large board at 300 dpi

QString link(const QString& path, const QString& text)
{
  return QStringLiteral("<a href=\"%1\">%2</a>").arg(QUrl::fromLocalFile(path).toString(), text.toHtmlEscaped());
}

/** argparse's answer to a sub-command it does not know (an older config_tool). */
bool unknownCommand(const QJsonObject& reply)
{
  const QString error = reply.value("error").toString();
  return error.contains("invalid choice") && error.contains("target");
}
}  // namespace

PrintableTarget::PrintableTarget(QPushButton* button, QLabel* label, ConfigToolClient* command_from, QObject* parent)
  : QObject(parent), button_(button), label_(label), command_from_(command_from), tool_(new ConfigToolClient(this))
{
  button_->setEnabled(false);
  connect(button_, &QPushButton::clicked, this, &PrintableTarget::write);
}

void PrintableTarget::setConfig(const QString& path, int unsaved)
{
  path_ = path;
  unsaved_ = unsaved;
  button_->setEnabled(!path_.isEmpty() && !busy());
}

QString PrintableTarget::outputFolder() const
{
  return path_.isEmpty() ? QString() : QFileInfo(path_).absoluteDir().filePath(QStringLiteral("targets"));
}

bool PrintableTarget::busy() const
{
  return tool_->busy();
}

void PrintableTarget::write()
{
  if (path_.isEmpty() || busy())
    return;
  tool_->copyCommandFrom(*command_from_);
  button_->setEnabled(false);
  label_->setStyleSheet(QString());
  label_->setText(QStringLiteral("Writing the printable target(s) into %1…").arg(outputFolder().toHtmlEscaped()));
  tool_->start({ "target", path_, "--out", outputFolder() }, {}, [this](const QJsonObject& r) { onReply(r); },
               kTargetTimeoutMs);
}

void PrintableTarget::onReply(const QJsonObject& reply)
{
  button_->setEnabled(!path_.isEmpty());
  targets_.clear();
  if (!reply.value("ok").toBool())
  {
    label_->setStyleSheet("color: #c62828;");
    label_->setText(unknownCommand(reply)
                        ? QStringLiteral("This config_tool cannot write printable targets (it has no 'target' command): "
                                         "update the atom_rviz_calibration package.")
                        : QStringLiteral("No printable target: %1")
                              .arg(reply.value("error").toString("config_tool gave no reason").toHtmlEscaped()));
    Q_EMIT written(false);
    return;
  }
  QStringList lines;
  for (const QJsonValue& v : reply.value("targets").toArray())
  {
    const QJsonObject o = v.toObject();
    PrintedTarget t;
    t.pdf = o.value("pdf").toString();
    t.png = o.value("png").toString();
    t.name = o.value("name").toString(o.value("pattern").toString(QFileInfo(t.pdf).completeBaseName()));
    t.width_mm = o.value("width_mm").toDouble();
    t.height_mm = o.value("height_mm").toDouble();
    t.paper = o.value("paper").toString();
    targets_.push_back(t);
    QStringList files;
    if (!t.pdf.isEmpty())
      files << link(t.pdf, "PDF");
    if (!t.png.isEmpty())
      files << link(t.png, "PNG");
    lines << QStringLiteral("<b>%1</b>: %2 × %3 mm, %4 — %5<br><small>%6</small>")
                 .arg(t.name.toHtmlEscaped())
                 .arg(t.width_mm, 0, 'f', 0)
                 .arg(t.height_mm, 0, 'f', 0)
                 .arg(t.paper.startsWith("larger") ? t.paper.toHtmlEscaped() : "fits " + t.paper.toHtmlEscaped(),
                      files.join(" · "),
                      QDir::toNativeSeparators(t.pdf.isEmpty() ? t.png : t.pdf).toHtmlEscaped());
  }
  if (lines.isEmpty())
    lines << QStringLiteral("config_tool wrote no target (the config has no pattern).");
  lines << QStringLiteral("Print at 100 % (no “fit to page”), then measure one square: it must be the configured size.");
  if (unsaved_ > 0)
    lines << QStringLiteral("<span style=\"color:#e68a00\">Drawn from the saved file: your %1 unsaved change(s) are not "
                            "in it (Update File first).</span>")
                 .arg(unsaved_);
  label_->setText(lines.join("<br>"));
  Q_EMIT written(!targets_.isEmpty());
}

}  // namespace atom_rviz_calibration
