"""What every result directory must hold (the core issue's list), shared by the CLI tests."""

ARRAYS = ("t", "q", "dq", "u", "p", "f", "p_d", "f_d", "e", "rho", "xi")
METRICS = (
    "status",
    "t_end",
    "inside_envelope",
    "first_violation",
    "min_normal_force",
    "contact_lost",
    "peak_torque",
    "drive_profile",
    "steady_state_error",
    "wall_time_s",
    "n_rhs",
)
