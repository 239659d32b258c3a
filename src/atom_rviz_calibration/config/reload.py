"""What changed between two normalised configs, and whether a running node can take it live.

The nodes' ``reload_config`` services re-read the saved config.yml and answer with
:func:`reload_answer`. Pure Python; never imports rospy.
"""

__all__ = ["changed_keys", "reload_answer", "INITIAL_ESTIMATE_USES", "COLLECT_DATA_LIVE"]

#: Keys that ``set_initial_estimate`` builds its markers and TF from (a change needs a restart);
#: ``*`` is any sensor.
INITIAL_ESTIMATE_USES = ("description_file", "description_path", "world_link", "anchored_sensor", "sensors",
                         "sensors.*", "sensors.*.parent_link", "sensors.*.child_link", "sensors.*.link",
                         "sensors.*.modality")
#: Keys ``collect_data`` applies without a restart.
COLLECT_DATA_LIVE = ("max_duration_between_msgs", "sensors.*.throttle", "package_name", "bag_file", "bag_path")
#: Keys nothing reads at run time (informational; changes are reported, never need a restart).
UNUSED = ("version",)


def changed_keys(old, new, prefix=""):
    """Dotted keys whose values differ (a whole added / removed entry is one key), sorted."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for k in sorted(set(old) | set(new), key=str):
            key = f"{prefix}.{k}" if prefix else str(k)
            if k not in old or k not in new:
                out.append(key)
            else:
                out += changed_keys(old[k], new[k], key)
        return out
    return [] if old == new else [prefix or "(the whole config)"]


def _matches(key, patterns):
    parts = key.split(".")
    for p in patterns:
        pp = p.split(".")
        if len(pp) == len(parts) and all(a == "*" or a == b for a, b in zip(pp, parts)):
            return True
        if len(parts) > len(pp) and pp == parts[:len(pp)] and "*" not in pp and p not in ("sensors",):
            return True  # a sub-key of a listed mapping (e.g. description_file.xyz)
    return False


def reload_answer(node, old, new, live=None, restart=None):
    """``(success, message, live keys)`` of a reload.

    Parameters
    ----------
    node : str
        The node's name, in the message.
    old, new : dict
        The config the node runs with and the one just read (normalised).
    live : tuple of str, optional
        Key patterns the node applies without a restart (every other change needs one) ...
    restart : tuple of str, optional
        ... or the patterns that need a restart (every other change is harmless for this node).

    Returns
    -------
    (bool, str, list of str)
        False with the keys that need a restart; True with what changed (applied live or unused).
    """
    keys = changed_keys(old, new)
    if not keys:
        return True, f"{node}: the saved config is the one running (nothing changed)", []
    if restart is not None:
        needs = [k for k in keys if _matches(k, restart)]
    else:
        needs = [k for k in keys if not _matches(k, tuple(live or ()) + UNUSED)]
    if needs:
        return False, (f"{node} must be restarted to use the saved config: {', '.join(needs[:8])}"
                       f"{' ...' if len(needs) > 8 else ''} changed"), []
    applied = [k for k in keys if restart is None and _matches(k, tuple(live or ()))]
    others = [k for k in keys if k not in applied]
    parts = []
    if applied:
        parts.append("applied " + ", ".join(applied))
    if others:
        parts.append(f"{node} does not use " + ", ".join(others[:8]) + (" ..." if len(others) > 8 else ""))
    return True, f"{node}: reloaded the config: " + "; ".join(parts), applied
