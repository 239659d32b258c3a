"""reload_config's rule: which changes a running node takes live, and which need a restart."""
import copy

from atom_rviz_calibration.config.reload import (COLLECT_DATA_LIVE, INITIAL_ESTIMATE_USES, changed_keys,
                                                 reload_answer)

CFG = {"version": 3, "world_link": "world", "anchored_sensor": "", "max_duration_between_msgs": 0.1,
       "sensors": {"cam": {"link": "cam_optical", "parent_link": "base", "child_link": "cam_link",
                           "topic_name": "/cam/image_raw", "modality": "rgb", "throttle": 5}},
       "calibration_patterns": {"p": {"size": 0.1}}}


def changed(**edits):
    new = copy.deepcopy(CFG)
    for dotted, value in edits.items():
        node = new
        *head, last = dotted.split("__")
        for k in head:
            node = node[k]
        if value is None:
            del node[last]
        else:
            node[last] = value
    return new


def test_changed_keys_names_leaves_and_whole_entries():
    new = changed(sensors__cam__throttle=2, max_duration_between_msgs=0.2)
    new["sensors"]["cam2"] = {"link": "x"}
    assert changed_keys(CFG, new) == ["max_duration_between_msgs", "sensors.cam.throttle", "sensors.cam2"]
    assert changed_keys(CFG, copy.deepcopy(CFG)) == []


def test_nothing_changed():
    ok, msg, applied = reload_answer("collect_data", CFG, copy.deepcopy(CFG), live=COLLECT_DATA_LIVE)
    assert ok and "nothing changed" in msg and applied == []


def test_collect_data_applies_throttle_and_max_duration_live():
    ok, msg, applied = reload_answer("collect_data", CFG, changed(sensors__cam__throttle=2,
                                                                 max_duration_between_msgs=0.2), live=COLLECT_DATA_LIVE)
    assert ok and applied == ["max_duration_between_msgs", "sensors.cam.throttle"], msg
    assert msg.startswith("collect_data: reloaded the config: applied max_duration_between_msgs")


def test_collect_data_needs_a_restart_for_a_new_topic_or_pattern():
    ok, msg, _ = reload_answer("collect_data", CFG, changed(sensors__cam__topic_name="/other/image_raw"),
                               live=COLLECT_DATA_LIVE)
    assert not ok and msg == ("collect_data must be restarted to use the saved config: "
                              "sensors.cam.topic_name changed")
    ok, msg, _ = reload_answer("collect_data", CFG, changed(calibration_patterns__p__size=0.2), live=COLLECT_DATA_LIVE)
    assert not ok and "calibration_patterns.p.size" in msg


def test_initial_estimate_ignores_what_it_does_not_use_and_restarts_for_its_frames():
    ok, msg, _ = reload_answer("set_initial_estimate", CFG, changed(sensors__cam__topic_name="/x"),
                               restart=INITIAL_ESTIMATE_USES)
    assert ok and "does not use sensors.cam.topic_name" in msg
    for edit in ({"sensors__cam__parent_link": "other"}, {"anchored_sensor": "cam"}, {"sensors__cam": None}):
        ok, msg, _ = reload_answer("set_initial_estimate", CFG, changed(**edit), restart=INITIAL_ESTIMATE_USES)
        assert not ok and msg.startswith("set_initial_estimate must be restarted"), (edit, msg)
