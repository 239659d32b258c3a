# Every editable sensor's current atomic transform, published (latched) by set_initial_estimate
# on every change: typed, dragged, reset, saved.
Header header
string[] sensors                 # config order; the anchored sensor is left out
geometry_msgs/Pose[] poses       # parent_link -> child_link of each sensor (m, unit quaternion)
string[] parent_links            # the frame each pose is expressed in
string[] child_links
bool[] changed_since_save        # the pose differs from the last saved one (Reset would move it)
