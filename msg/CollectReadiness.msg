# collect_data's readiness to save a collection (/collect_data/readiness, ~5 Hz, latched).
Header header
string[] sensors        # config order
bool[] detected         # the pattern is detected in the sensor's newest labelled message
bool[] still            # its detection stood still over the last still window (~0.5 s)
bool[] fresh            # its newest message is within max_duration_between_msgs of the newest sensor's
string[] reasons        # per sensor: "" when detected+still+fresh, else one short reason a person can act on
bool ready              # a Save now would be accepted (sensors that do not detect the pattern do not veto)
bool auto_save          # the auto-save switch (/collect_data/set_auto_save)
string message          # one line summary, e.g. "ready to save" / "not ready: hand_camera: moving (...)"
# labelling per sensor (config order), since the node started; a worker per sensor labels the newest message
int64[] received        # messages received
int64[] labelled        # messages labelled
int64[] dropped         # left unlabelled because labelling was slower than the messages (the log says so too)
float32[] label_ms      # median labelling time of its last 20 messages, ms (0: none labelled yet)
