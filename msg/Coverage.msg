# How well the saved collections determine every sensor's atomic transform, per degree of freedom.
# Published (latched) by collect_data on /collect_data/coverage after every save / delete.
Header header
int32 n_collections
string[] sensors                # config order; the anchored sensor is left out
float64[] sigma                 # 6 per sensor, x y z roll pitch yaw (m, m, m, rad, rad, rad); NaN = unobservable
float64[] target_sigma          # 6 values (the same for every sensor): x y z (m), roll pitch yaw (rad)
float64[] percent               # 6 per sensor: 100 * min(1, target / sigma) (0 when unobservable)
string weakest                  # e.g. "lidar2d roll"; "" when there is nothing to judge
string hint                     # plain advice for the weakest DOF
bool sufficient                 # every DOF of every sensor at 100 %
string message                  # one line
float64 overall_percent         # mean of the per-DOF percentages
string status                   # "ok", or "not_enough_data" / "failed" with the reason in message
