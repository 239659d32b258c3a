# Progress of one calibrate run, published latched on /calibrate/progress.
Header header
# Solver iteration (0 = initial guess, before any step).
uint32 iteration
# Sum of squared weighted residuals (dimensionless: each residual divided by its modality's sigma).
float64 total_error
# Per-sensor root-mean-square residual, in that sensor's own units (sensor_units[i]: "px" or "m").
string[] sensor_names
float64[] sensor_rms
string[] sensor_units
# Seconds since the optimisation started.
float64 elapsed
# One of: "starting", "running", "converged", "stopped", "failed".
string status
# Human-readable detail (convergence reason, error text).
string message
