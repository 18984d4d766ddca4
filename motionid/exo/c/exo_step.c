/* See exo_step.h. Mirrors motionid/exo/{controller,state_machine,ik,kinematics,safety}.py. */
#include <math.h>
#include <string.h>
#include "exo_step.h"

enum { SENSOR_NAN = 1, SENSOR_STALE = 2, SENSOR_RANGE = 4, IK_FAILED = 8, SWING_TOO_LONG = 16,
       STANCE_TOO_LONG = 32, STANCE_LEG_SENSOR = 64 };
enum { SWING = 0, STANCE = 1 };
enum { NO_EVENT = 0, HEEL_STRIKE = 1, TOE_OFF = 2 };
enum { S_TIME = 0, S_TRUNK = 1, S_TRUNK_RATE = 2, S_HIP = 0, S_HIP_RATE = 1, S_KNEE = 2,
       S_KNEE_RATE = 3, S_GRF = 4 };
enum { C_HIP_TORQUE = 0, C_KNEE_TORQUE, C_PHASE, C_ACTIVE, C_FAULT, C_HIP_REF, C_KNEE_REF,
       C_TARGET_X, C_TARGET_Y, C_IK_ITER };
static const int S_LEG[2] = {3, 8};
static const int C_LEG[2] = {0, 10};

#define FALLBACK_KNEE 0.5
#define FALLBACK_HIP_LEAD 0.25
#define MAX_STEP 0.3
#define PI 3.141592653589793

int exo_state_size(void) { return (int)sizeof(exo_state); }

void exo_reset(exo_state *st) {
    memset(st, 0, sizeof(*st));
    for (int i = 0; i < 2; i++) st->legs[i].phase = STANCE;
}

static int check_value(double v, double lo, double hi) {
    if (!isfinite(v)) return SENSOR_NAN;
    if (v < lo || v > hi) return SENSOR_RANGE;
    return 0;
}

static double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

static double shape(const double *a, int n, double s) {
    double out = 0.0;
    for (int j = n - 1; j >= 0; j--) out = (out + a[j]) * s;
    return out;
}

/* motionid.exo.feedforward.swing_leg_torques */
static void leg_torques(const double *m, double l1, double g, double p1, double p2, double w1,
                        double w2, double a1, double a2, double *th, double *tk) {
    double m1 = m[0], c1 = m[1], i1 = m[2], m2 = m[3], c2 = m[4], i2 = m[5], jh = m[6],
           jk = m[7];
    double d = p1 - p2;
    double m12 = m2 * l1 * c2 * cos(d) - jk;
    double m11 = i1 + m1 * c1 * c1 + m2 * l1 * l1 + jh + jk;
    double m22 = i2 + m2 * c2 * c2 + jk;
    double h = m2 * l1 * c2 * sin(d);
    double q1 = m11 * a1 + m12 * a2 + h * w2 * w2 + (m1 * c1 + m2 * l1) * g * sin(p1);
    double q2 = m12 * a1 + m22 * a2 - h * w1 * w1 + m2 * c2 * g * sin(p2);
    *th = q1 + q2;
    *tk = -q2;
}

static void ankle_from_hip(double trunk, double hip, double knee, double lt, double ls,
                           double *x, double *y) {
    double phi = trunk + hip, a = phi - knee;
    *x = lt * sin(phi) + ls * sin(a);
    *y = -lt * cos(phi) - ls * cos(a);
}

static void ankle_velocity(double trunk, double hip, double knee, double trunk_rate,
                           double hip_rate, double knee_rate, double lt, double ls,
                           double *vx, double *vy) {
    double phi = trunk + hip, a = phi - knee;
    double wt = trunk_rate + hip_rate, ws = wt - knee_rate;
    *vx = lt * cos(phi) * wt + ls * cos(a) * ws;
    *vy = lt * sin(phi) * wt + ls * sin(a) * ws;
}

/* returns converged; *iters the iterations used */
static int newton(double px, double py, double trunk, double *hip, double *knee, double lt,
                  double ls, int max_iter, double tol, int *iters) {
    double h = *hip, k = *knee;
    for (int it = 0; it <= max_iter; it++) {
        double phi = trunk + h, a = phi - k;
        double s1 = sin(phi), c1 = cos(phi), s2 = sin(a), c2 = cos(a);
        double rx = lt * s1 + ls * s2 - px;
        double ry = -lt * c1 - ls * c2 - py;
        if (fabs(rx) < tol && fabs(ry) < tol) {
            *hip = h; *knee = k; *iters = it;
            return 0.0 < k && k < PI && -PI < h && h < PI;
        }
        if (it == max_iter) break;
        double j11 = lt * c1 + ls * c2, j12 = -ls * c2;
        double j21 = lt * s1 + ls * s2, j22 = -ls * s2;
        double det = j11 * j22 - j12 * j21;
        if (fabs(det) < 1e-9) { *hip = h; *knee = k; *iters = it; return 0; }
        double dh = (j22 * rx - j12 * ry) / det;
        double dk = (-j21 * rx + j11 * ry) / det;
        double big = fabs(dh) > fabs(dk) ? fabs(dh) : fabs(dk);
        if (big > MAX_STEP) { dh *= MAX_STEP / big; dk *= MAX_STEP / big; }
        h -= dh;
        k -= dk;
    }
    *hip = h; *knee = k; *iters = max_iter;
    return 0;
}

static int newton_ik(double px, double py, double trunk, double *hip, double *knee, double lt,
                     double ls, int max_iter, double tol, int *iters) {
    int n = 0, m = 0;
    double h = *hip, k = *knee;
    if (newton(px, py, trunk, &h, &k, lt, ls, max_iter, tol, &n)) {
        *hip = h; *knee = k; *iters = n;
        return 1;
    }
    double h0 = atan2(px, -py) - trunk + FALLBACK_HIP_LEAD, k0 = FALLBACK_KNEE;
    int ok = newton(px, py, trunk, &h0, &k0, lt, ls, max_iter, tol, &m);
    *hip = h0; *knee = k0; *iters = n + m;
    return ok;
}

static int detector_update(exo_leg *L, const exo_config *c, double t, double grf) {
    if (!L->started) {
        L->started = 1;
        L->phase = grf >= c->grf_threshold ? STANCE : SWING;
        L->since = t;
        return NO_EVENT;
    }
    if (L->phase == STANCE) {
        if (grf < c->grf_threshold && t - L->since >= c->min_stance) {
            L->phase = SWING; L->since = t; return TOE_OFF;
        }
    } else if (grf >= c->grf_on_level && t - L->since >= c->min_swing) {
        L->phase = STANCE; L->since = t; return HEEL_STRIKE;
    }
    return NO_EVENT;
}

static void set_fault(exo_leg *L, int bits) { L->fault |= bits; L->clean_stance = 0; }

static void checks(exo_state *st, const exo_config *c, const double *s) {
    double t = s[S_TIME];
    int packet = 0;
    if (!isfinite(t)) packet = SENSOR_NAN;
    else if (st->have_time && (t <= st->last_time || t - st->last_time > c->stale_after))
        packet = SENSOR_STALE;
    if (isfinite(t) && (!st->have_time || t > st->last_time)) {
        st->last_time = t; st->have_time = 1;
    }
    packet |= check_value(s[S_TRUNK], c->trunk_lo, c->trunk_hi);
    packet |= check_value(s[S_TRUNK_RATE], -c->rate_max, c->rate_max);
    for (int i = 0; i < 2; i++) {
        int o = S_LEG[i], b = packet;
        b |= check_value(s[o + S_HIP], c->hip_lo, c->hip_hi);
        b |= check_value(s[o + S_HIP_RATE], -c->rate_max, c->rate_max);
        b |= check_value(s[o + S_KNEE], c->knee_lo, c->knee_hi);
        b |= check_value(s[o + S_KNEE_RATE], -c->rate_max, c->rate_max);
        b |= check_value(s[o + S_GRF], c->grf_lo, c->grf_hi);
        st->legs[i].bits = b;
    }
}

static void phases(exo_state *st, const exo_config *c, const double *s, double t) {
    for (int i = 0; i < 2; i++) {
        exo_leg *L = &st->legs[i];
        L->event = 0;
        if (L->bits) continue;
        L->event = detector_update(L, c, t, s[S_LEG[i] + S_GRF]);
    }
    for (int i = 0; i < 2; i++) {
        exo_leg *L = &st->legs[i], *O = &st->legs[1 - i];
        if (L->bits) {
            set_fault(L, L->bits);
            if (L->phase == STANCE && O->phase == SWING && O->swing_ok)
                set_fault(O, STANCE_LEG_SENSOR);
            continue;
        }
        if (L->event == HEEL_STRIKE) {
            L->clean_stance = 1;
            L->swing_ok = 0;
        } else if (L->event == TOE_OFF) {
            if (L->fault && L->clean_stance) L->fault = 0;
            L->clean_stance = 0;
            L->swing_start = t;
            L->swing_ok = O->phase == STANCE;
            L->fresh = 1;
        }
        double d = t - L->since;
        if (L->phase == STANCE && d > c->max_stance) set_fault(L, STANCE_TOO_LONG);
        else if (L->phase == SWING && d > c->max_swing) set_fault(L, SWING_TOO_LONG);
    }
}

static int drive(exo_state *st, const exo_config *c, int i, double t, const double *s,
                 double *out) {
    exo_leg *L = &st->legs[i];
    int o = C_LEG[i], so = S_LEG[1 - i], wo = S_LEG[i];
    double lt = c->thigh, ls = c->shank, big_t = c->swing_duration;
    double trunk = s[S_TRUNK], trunk_rate = s[S_TRUNK_RATE];
    double ax, ay, avx, avy;
    ankle_from_hip(trunk, s[so + S_HIP], s[so + S_KNEE], lt, ls, &ax, &ay);
    ankle_velocity(trunk, s[so + S_HIP], s[so + S_KNEE], trunk_rate, s[so + S_HIP_RATE],
                   s[so + S_KNEE_RATE], lt, ls, &avx, &avy);
    double hip = s[wo + S_HIP], knee = s[wo + S_KNEE];
    int fresh = L->fresh;
    if (fresh) {
        double sx, sy;
        L->fresh = 0;
        ankle_from_hip(trunk, hip, knee, lt, ls, &sx, &sy);
        L->sta_x = sx - ax; L->sta_y = sy - ay;
        L->hip_ref = hip; L->knee_ref = knee;
        L->rate_history = 0;
        L->vel = avx;
    } else if (c->velocity_filter > 0.0) { /* first-order low-pass, exact for a held input */
        L->vel = L->vel + (1.0 - exp(-(t - L->ref_time) / c->velocity_filter)) * (avx - L->vel);
    } else {
        L->vel = avx;
    }
    double tau = t - L->swing_start;
    double rem = big_t - tau;
    if (rem < 0.0) rem = 0.0;
    double w0 = c->omega0;
    double x_fp = clamp((c->p1 * -ax + c->p2 * -L->vel / w0) * exp(w0 * rem), c->step_lo, c->step_hi);
    if (!fresh) {
        double dmax = c->target_rate_max * (t - L->ref_time);
        x_fp = clamp(x_fp, L->target - dmax, L->target + dmax);
    }
    L->target = x_fp;
    double sn = tau / big_t;
    if (sn > 1.0) sn = 1.0;
    double land_y = c->landing_height[i];
    double dx = x_fp - L->sta_x, dy = land_y - L->sta_y;
    double tx = L->sta_x + dx * shape(c->path_x, c->nx, sn) + ax;
    double ty;
    if (c->lift_mode)
        ty = L->sta_y + dy * sn + (shape(c->lift[i], c->nl[i], sn) - sn * c->lift_sum[i]) + ay;
    else
        ty = L->sta_y + dy * shape(c->path_y, c->ny, sn) + ay;
    double dist = sqrt(tx * tx + ty * ty);
    if (dist > c->reach_soft) { /* smooth pull inside the reach (tanh < 1) */
        double span = c->reach - c->reach_soft;
        double pulled = c->reach_soft + span * tanh((dist - c->reach_soft) / span);
        tx *= pulled / dist;
        ty *= pulled / dist;
    }
    double h = L->hip_ref, k = L->knee_ref;
    int iters = 0;
    if (!newton_ik(tx, ty, trunk, &h, &k, lt, ls, c->ik_max_iter, c->ik_tol, &iters)) {
        set_fault(L, IK_FAILED);
        return 0;
    }
    double rm = c->ref_rate_max, hd_ref, kd_ref;
    if (fresh) {
        hd_ref = clamp(s[wo + S_HIP_RATE], -rm, rm);
        kd_ref = clamp(s[wo + S_KNEE_RATE], -rm, rm);
    } else {
        double dt = t - L->ref_time;
        hd_ref = clamp((h - L->hip_ref) / dt, -rm, rm);
        kd_ref = clamp((k - L->knee_ref) / dt, -rm, rm);
    }
    double h_cmd = clamp(h, c->hip_ref_lo, c->hip_ref_hi);
    double k_cmd = clamp(k, c->knee_ref_lo, c->knee_ref_hi);
    double tau_h = c->kp_hip * (h_cmd - hip) + c->kd_hip * (hd_ref - s[wo + S_HIP_RATE]);
    double tau_k = c->kp_knee * (k_cmd - knee) + c->kd_knee * (kd_ref - s[wo + S_KNEE_RATE]);
    if (c->ff) {
        double hdd = 0.0, kdd = 0.0, ff_h, ff_k;
        if (L->rate_history) { /* backward difference of the reference rates */
            double am = c->ref_accel_max, dt = t - L->ref_time;
            hdd = clamp((hd_ref - L->hip_rate_ref) / dt, -am, am);
            kdd = clamp((kd_ref - L->knee_rate_ref) / dt, -am, am);
        }
        double w1 = trunk_rate + hd_ref;
        leg_torques(c->model, lt, c->gravity, trunk + h_cmd, trunk + h_cmd - k_cmd, w1,
                    w1 - kd_ref, hdd, hdd - kdd, &ff_h, &ff_k);
        tau_h += ff_h;
        tau_k += ff_k;
    }
    L->rate_history = !fresh;
    L->hip_rate_ref = hd_ref; L->knee_rate_ref = kd_ref;
    L->hip_ref = h; L->knee_ref = k; L->ref_time = t;
    out[o + C_HIP_TORQUE] = clamp(tau_h, -c->hip_torque_max, c->hip_torque_max);
    out[o + C_KNEE_TORQUE] = clamp(tau_k, -c->knee_torque_max, c->knee_torque_max);
    out[o + C_HIP_REF] = h_cmd;
    out[o + C_KNEE_REF] = k_cmd;
    out[o + C_TARGET_X] = x_fp;
    out[o + C_TARGET_Y] = land_y;
    out[o + C_IK_ITER] = iters;
    return 1;
}

void exo_step(exo_state *st, const exo_config *c, const double *s, double *out) {
    checks(st, c, s);
    double t = s[S_TIME];
    phases(st, c, s, t);
    for (int i = 0; i < 2; i++) {
        exo_leg *L = &st->legs[i], *O = &st->legs[1 - i];
        int o = C_LEG[i];
        if (L->swing_ok && O->phase != STANCE) L->swing_ok = 0;
        int driven = L->phase == SWING && L->swing_ok && L->fault == 0 && !L->bits && !O->bits
                     && drive(st, c, i, t, s, out);
        if (!driven) {
            out[o + C_HIP_TORQUE] = 0.0;
            out[o + C_KNEE_TORQUE] = 0.0;
            out[o + C_HIP_REF] = NAN;
            out[o + C_KNEE_REF] = NAN;
            out[o + C_TARGET_X] = NAN;
            out[o + C_TARGET_Y] = NAN;
            out[o + C_IK_ITER] = 0.0;
        }
        out[o + C_PHASE] = L->phase;
        out[o + C_ACTIVE] = driven ? 1.0 : 0.0;
        out[o + C_FAULT] = L->fault;
    }
}

void exo_run(exo_state *st, const exo_config *c, const double *sensors, int n, double *outs) {
    for (int k = 0; k < n; k++)
        exo_step(st, c, sensors + (long)k * EXO_N_SENSORS, outs + (long)k * EXO_N_COMMANDS);
}
