/* The exoskeleton foot-placement controller step (motionid.exo.controller), in C.
 *
 * Same operations in the same order as the Python step, so both give the same commands to
 * rounding (the test compares them to 1e-9 over a replayed recording). No allocation, no
 * solver; the settings come from the generated exo_config.h (motionid exo codegen).
 * Sensor and command layouts: motionid/exo/layout.py.
 */
#ifndef EXO_STEP_H
#define EXO_STEP_H

#define EXO_N_SENSORS 13
#define EXO_N_COMMANDS 20
#define EXO_MAX_ORDER 10

typedef struct {
    double p1, p2;
    int nx, ny;
    double path_x[EXO_MAX_ORDER], path_y[EXO_MAX_ORDER];
    double thigh, shank, omega0, swing_duration, landing_height[2];
    int lift_mode, nl[2];           /* vertical path: 0 span (eq. 7.2), 1 line plus lift */
    double lift[2][EXO_MAX_ORDER];  /* per leg (0, B_2, ..., B_N) [m] */
    double lift_sum[2];             /* per leg B_2 + ... + B_N [m] */
    int ff;                         /* 1: swing-leg inverse dynamics added to the PD */
    double model[8];                /* motionid.exo.feedforward.MODEL_FIELDS */
    double gravity, ref_accel_max;
    double velocity_filter;         /* [s]; 0: none */
    double kp_hip, kd_hip, kp_knee, kd_knee;
    double grf_threshold, grf_on_level, min_stance, min_swing, max_stance, max_swing;
    double stale_after;
    double hip_lo, hip_hi, knee_lo, knee_hi, trunk_lo, trunk_hi, rate_max, grf_lo, grf_hi;
    double hip_ref_lo, hip_ref_hi, knee_ref_lo, knee_ref_hi, ref_rate_max;
    double hip_torque_max, knee_torque_max, step_lo, step_hi, target_rate_max, reach,
        reach_soft;
    int ik_max_iter;
    double ik_tol;
} exo_config;

typedef struct {
    int started, phase;
    double since;
    int fault, clean_stance, swing_ok, fresh, bits, event;
    double swing_start, sta_x, sta_y, hip_ref, knee_ref, ref_time, target;
    double hip_rate_ref, knee_rate_ref, vel;
    int rate_history;             /* a differenced reference rate exists */
} exo_leg;

typedef struct {
    exo_leg legs[2];
    double last_time;
    int have_time;
} exo_state;

void exo_reset(exo_state *st);
void exo_step(exo_state *st, const exo_config *c, const double *s, double *out);
int exo_state_size(void);
/* n ticks in a row: sensors (n x 13) to commands (n x 20), row-major. */
void exo_run(exo_state *st, const exo_config *c, const double *sensors, int n, double *outs);
/* the settings of the generated exo_config.c */
const exo_config *exo_config_get(void);

#endif
