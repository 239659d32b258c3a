#pragma once

#include <QObject>
#include <QString>

namespace atom_rviz_calibration
{
class BackendLink;

/**
 * @brief Shows one collection in RViz: asks collect_data's `/collect_data/show_collection`
 * (ShowCollection) to publish it on `/collect_data/selected/...` (each camera's image with its
 * corners, each LiDAR's labelled cloud, the pattern's pose; with a results file the reprojections,
 * residuals and calibrated poses too).
 *
 * Calls run on their own BackendLink worker (a slow render never delays Save Collection); while one
 * is in flight only the newest request waits, so stepping through the tree with ↑/↓ asks for the
 * row the user stopped on, not for every row passed.
 */
class CollectionViewer : public QObject
{
  Q_OBJECT
public:
  static constexpr const char* kService = "/collect_data/show_collection";

  explicit CollectionViewer(QObject* parent = nullptr);

  /** @brief Show @p collection ("" clears the view). */
  void show(const QString& collection);
  /** @brief calibrate's results (-rf JSON) to show with each collection ("" for none); shows the current one again. */
  void setResultsFile(const QString& path);

  const QString& resultsFile() const { return results_file_; }
  /** @brief The collection the node last showed ("" when none). */
  const QString& shown() const { return shown_; }
  BackendLink* link() { return link_; }

Q_SIGNALS:
  /** @brief A line for the tab's status line (what is shown, or why not). */
  void status(const QString& text, bool error);
  /** @brief The node now shows @p collection on its topics. */
  void shownCollection(const QString& collection);

private:
  void send(const QString& collection);

  BackendLink* link_;
  QString results_file_;
  QString shown_;
  QString wanted_;
  bool in_flight_ = false;
  bool queued_ = false;
};

}  // namespace atom_rviz_calibration
