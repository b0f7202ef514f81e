"""The GEO experiment's cases, readings and result keys (shared by its runs, figures and report)."""

CASES = [('decoupled_calm', 'decoupled', 'calm', False),
         ('coupled_calm', 'coupled', 'calm', True),
         ('coupled_tumbling', 'coupled', 'tumbling', True)]
ATT = {'attctl': True, 'attfree': False}
READINGS = {'thrust': True, 'printed': False}     # omega_RI with / without the thrust term
READING_SUFFIX = {'thrust': '', 'printed': '__wri_printed'}
HOLD_SUFFIX = {'zoh': '', 'continuous': '__continuous'}
RESULT_KEYS = ('approach_time_s', 'peak_force_N', 'delta_v_m_s', 'max_out_of_plane_m',
               'attitude_settle_time_s', 'peak_torque_Nm', 'diverged')
