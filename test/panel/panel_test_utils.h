// Helpers for the panel's Qt tests: event-loop waits, message-box answering, message recorders.
#pragma once

#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFile>
#include <QMessageBox>
#include <QPushButton>
#include <QTimer>

#include <functional>
#include <mutex>
#include <ostream>
#include <vector>

#include <ros/ros.h>

/** gtest prints a QString as its text (not as bytes) in failure messages. */
inline void PrintTo(const QString& s, std::ostream* os)
{
  *os << '"' << s.toStdString() << '"';
}

/** ... and a QString streamed into a failure message. */
inline std::ostream& operator<<(std::ostream& os, const QString& s)
{
  return os << s.toStdString();
}

namespace panel_test
{
/** Run the real Qt event loop until @p done() is true or @p timeout_ms passes. */
inline bool waitFor(const std::function<bool()>& done, int timeout_ms = 4000)
{
  if (done())
    return true;
  QEventLoop loop;
  QElapsedTimer clock;
  clock.start();
  QTimer check;
  QObject::connect(&check, &QTimer::timeout, &loop, [&]() {
    if (done() || clock.elapsed() > timeout_ms)
      loop.quit();
  });
  check.start(2);
  loop.exec();
  return done();
}

inline void pump(int ms)
{
  waitFor([]() { return false; }, ms);
}

/** The text of file @p path ("" when it cannot be read). */
inline QString readFile(const QString& path)
{
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

/**
 * Answer the next modal QMessageBox with @p button and record its text. Returns a shared flag
 * and text the test can inspect afterwards.
 */
struct BoxAnswer
{
  bool seen = false;
  QString text;
};
inline std::shared_ptr<BoxAnswer> answerNextMessageBox(QMessageBox::StandardButton button)
{
  auto answer = std::make_shared<BoxAnswer>();
  auto* timer = new QTimer;
  QObject::connect(timer, &QTimer::timeout, [timer, answer, button]() {
    auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
    if (!box)
      return;
    answer->seen = true;
    answer->text = box->text();
    if (QAbstractButton* b = box->button(button))
      b->click();
    else
      box->reject();
    timer->stop();
    timer->deleteLater();
  });
  timer->start(10);
  return answer;
}

/** Records every message on a topic (callbacks on the global queue, spun by an AsyncSpinner). */
template <class Msg>
class Recorder
{
public:
  explicit Recorder(const std::string& topic)
  {
    sub_ = ros::NodeHandle().subscribe<Msg>(topic, 1000, [this](const boost::shared_ptr<const Msg>& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      msgs_.push_back(*m);
    });
  }
  size_t count()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return msgs_.size();
  }
  std::vector<Msg> messages()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return msgs_;
  }
  Msg last()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return msgs_.back();
  }
  bool connected() const { return sub_.getNumPublishers() > 0; }

private:
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<Msg> msgs_;
};

/** Max gap between ticks of a 5 ms QTimer: how long the GUI thread stalled. */
class Heartbeat
{
public:
  void start()
  {
    clock_.start();
    last_ = 0;
    max_gap_ = 0;
    QObject::connect(&timer_, &QTimer::timeout, [this]() {
      const qint64 now = clock_.elapsed();
      max_gap_ = std::max(max_gap_, now - last_);
      last_ = now;
    });
    timer_.start(5);
  }
  qint64 stop()
  {
    timer_.stop();
    timer_.disconnect();
    return std::max(max_gap_, clock_.elapsed() - last_);
  }

private:
  QTimer timer_;
  QElapsedTimer clock_;
  qint64 last_ = 0, max_gap_ = 0;
};

}  // namespace panel_test
