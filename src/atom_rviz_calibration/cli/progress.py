"""calibrate's progress reports: printed lines, and the latched /calibrate/progress topic.

A progress record is a dict ``{"iteration", "total_error", "sensor_rms": {sensor: rms},
"units": {sensor: "px" | "m"}, "elapsed" (s), "status", "message"}``. The ROS part (rospy,
rosgraph, the generated message) is imported only when a master is up. Every wait here is bounded
in wall-clock time: none depends on ROS time advancing (a stopped bag with /use_sim_time).
"""
import sys
import time

__all__ = ["PrintProgress", "RosProgress", "make_progress", "LINGER"]

LINGER = 0.3  # s (wall clock) the final latched record is given to reach the subscribers


class PrintProgress:
    """Progress to stdout (one line per iteration with -vo, else start and end only)."""

    def __init__(self, every=False, stream=sys.stdout):
        self.every, self.stream, self.header, self.last = every, stream, False, None

    def __call__(self, rec):
        key = (rec["iteration"], rec["status"])
        if not (self.every or rec["status"] != "running") or key == self.last or not rec.get("sensor_rms"):
            return
        self.last = key
        names = list(rec["sensor_rms"])
        if not self.header:
            print("iter  total_error       elapsed  " + "  ".join(f"{n}[{'mm' if rec['units'][n] == 'm' else 'px'}]"
                                                          for n in names) + "  status", file=self.stream)
            self.header = True
        vals = "  ".join(f"{rec['sensor_rms'][n] * (1e3 if rec['units'][n] == 'm' else 1):.4f}".rjust(len(n) + 4)
                         for n in names)
        print(f"{rec['iteration']:4d}  {rec['total_error']:14.6g}  {rec['elapsed']:7.3f}s  {vals}  {rec['status']}",
              file=self.stream, flush=True)


class RosProgress:
    """Publishes OptimizationProgress latched on /calibrate/progress (rospy imported here only)."""

    def __init__(self):
        import rospy  # noqa: PLC0415
        from ..msg import OptimizationProgress  # noqa: PLC0415
        self.rospy, self.Msg = rospy, OptimizationProgress
        rospy.init_node("calibrate", anonymous=True, disable_signals=True)
        self.pub = rospy.Publisher("/calibrate/progress", OptimizationProgress, queue_size=10, latch=True)
        self._wait_for_subscribers(2.0)

    def _wait_for_subscribers(self, timeout):
        """Wait (at most ``timeout`` s) until the subscribers the master knows (the panel) are connected.

        A latched topic keeps only its last message: without this, a solve faster than the
        connection handshake (~0.1-1 s) loses its first iterations from the panel's live plots.
        """
        try:
            import rosgraph  # noqa: PLC0415
            subs = rosgraph.Master(self.rospy.get_name()).getSystemState()[1]
        except Exception:  # no answer from the master: publish as before
            return
        wanted = sum(len(nodes) for topic, nodes in subs if topic == "/calibrate/progress")
        deadline = time.monotonic() + timeout
        while self.pub.get_num_connections() < wanted and time.monotonic() < deadline:
            time.sleep(0.02)

    def __call__(self, rec):
        m = self.Msg()
        m.header.stamp = self.rospy.Time.now()
        m.iteration, m.total_error, m.elapsed = int(rec["iteration"]), float(rec["total_error"]), float(rec["elapsed"])
        names = list(rec.get("sensor_rms", {}))
        m.sensor_names = names
        m.sensor_rms = [float(rec["sensor_rms"][n]) for n in names]
        m.sensor_units = [rec["units"][n] for n in names]
        m.status, m.message = rec["status"], rec.get("message", "")
        self.pub.publish(m)
        if m.status in ("converged", "stopped", "failed"):
            # let the last (latched) message reach subscribers before exiting; wall-clock time, so
            # it ends even with /use_sim_time set and no /clock (rospy.sleep would wait for ROS time)
            time.sleep(LINGER)


def make_progress(args):
    """Callables receiving progress records: the printer, plus ROS when a master is up."""
    sinks = [PrintProgress(every=args.view_optimization)]
    try:
        import rosgraph  # noqa: PLC0415
        if rosgraph.is_master_online():
            sinks.append(RosProgress())
    except Exception as exc:  # noqa: BLE001 - no ROS is a normal way to run this command
        if args.verbose:
            print(f"note: not publishing progress on ROS ({exc})")
    return lambda rec: [s(rec) for s in sinks]
