#pragma once

#include <QMap>
#include <QTimer>
#include <QWidget>

#include <array>
#include <memory>
#include <string>

#ifndef Q_MOC_RUN
#include <rviz/config.h>
#endif

#include "atom_rviz_calibration/common/backend_link.h"
#include "atom_rviz_calibration/common/dataset_summary.h"
#include "atom_rviz_calibration/common/panel_types.h"

namespace Ui
{
class CollectDataTab;
}

namespace atom_rviz_calibration
{
class MarkerMirror;
class ReadinessView;
class SliderSpinBox;

/**
 * @brief Collect Data tab: the live "ready to save" lights and the auto-save switch
 * (ReadinessView), the collections tree, LiDAR seed positioning, Save / Delete Collection.
 *
 * The tree is rebuilt from /collect_data/get_dataset (fetched and parsed on a worker) after every
 * save or delete, on Refresh and, while auto-save is on, every few seconds. The LiDAR seed markers
 * of the `data_labeler` marker server are moved and followed through a MarkerMirror.
 */
class CollectDataTab : public QWidget
{
  Q_OBJECT
public:
  explicit CollectDataTab(QWidget* parent = nullptr);
  ~CollectDataTab() override;

  /** @brief Start the marker mirror and polling for the back end (call once ROS is up). */
  void initializeRos();

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  BackendLink* backend() { return backend_; }
  MarkerMirror* markers() { return markers_; }
  ReadinessView* readiness() { return readiness_; }
  /** @brief The collection selected in the tree ("" when none). */
  QString selectedCollection() const { return selected_; }
  const DatasetSummary& dataset() const { return dataset_; }

public Q_SLOTS:
  void setConfig(const atom_rviz_calibration::ConfigSummary& summary);
  void onRefreshClicked();

Q_SIGNALS:
  /**
   * @brief The dataset changed: its collections (names in order), its path and a ground truth
   * found beside it ("" when unknown / none).
   */
  void datasetChanged(const QStringList& collections, const QString& dataset_path, const QString& ground_truth);
  void settingsChanged();

private Q_SLOTS:
  void onSaveClicked();
  void onDeleteClicked();
  void onTreeSelectionChanged();
  void onSeedSensorChanged();
  void onAvailabilityChanged(bool available);

private:
  static CallResult computeSave(ServiceClients& clients);
  static CallResult computeDelete(ServiceClients& clients, const std::string& collection);
  static CallResult computeRefresh(ServiceClients& clients);

  void onSaveDone(const CallResult& r);
  void onDeleteDone(const QString& collection, const CallResult& r);
  void onRefreshDone(const CallResult& r);
  void showSelectedCollection();
  QString seedSensor() const;
  void onSeedEdited();
  void onMarkerPose(const QString& name, bool first);
  void showSeed();
  void updateEnabled();
  void setStatus(const QString& text, bool error = false);

  std::unique_ptr<Ui::CollectDataTab> ui_;
  std::array<SliderSpinBox*, 3> axes_{};
  BackendLink* backend_;
  MarkerMirror* markers_;
  ReadinessView* readiness_;
  QTimer auto_refresh_;
  QMap<QString, QString> seed_frames_;  // LiDAR -> its data frame (the seed's frame until the server names one)
  DatasetSummary dataset_;
  QString selected_;
  QString pending_seed_sensor_;
  bool busy_ = false;
};

}  // namespace atom_rviz_calibration
