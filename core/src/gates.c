/* gates.c: the gate codes and the state-level plausibility gates of one
 * pre-impact state (strikelab/gates.h): is anything under the ground, is
 * the contact point coming down, does the impact push the foot up. Shared
 * by the pipeline (every strike) and the server's /evaluate. No I/O, no
 * allocation. */
#include "strikelab/gates.h"
#include "strikelab/lists.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const names[SL_NGATE] = {SL_LIST_GATE(SL_LIST_AT)};

const char *sl_gate_name(int gate) {
    return gate >= 0 && gate < SL_NGATE ? names[gate] : NULL;
}

int sl_gate_from_name(const char *name) {
    for (int g = 0; name && g < SL_NGATE; g++)
        if (!strcmp(name, names[g]))
            return g;
    return -1;
}

/* "knee_l" -> "left knee", "toe_r" -> "right toe", "hip" -> "hip". */
static void words(char *out, size_t n, const char *name) {
    size_t l = strlen(name);
    if (l > 2 && name[l - 2] == '_' && (name[l - 1] == 'l' || name[l - 1] == 'r'))
        snprintf(out, n, "%s %.*s", name[l - 1] == 'l' ? "left" : "right", (int)(l - 2), name);
    else
        snprintf(out, n, "%s", name);
}

static void add_text(char *buf, size_t n, const char *msg) {
    size_t l = strlen(buf);
    if (l + 3 < n)
        snprintf(buf + l, n - l, "%s%s", l ? "; " : "", msg);
}

/* A point of the hindfoot frame of foot f (origin at its proximal point,
 * x toward its distal point) in the world; -1 if the foot's points are not
 * both present. */
static int foot_point(double out[2], const sl_model *m, int f, const double (*P)[2],
                      unsigned present, const double local[2]) {
    int hf = m->foot_segment[f], a = m->proximal[hf], b = m->distal[hf];
    if (!((present >> a) & 1u) || !((present >> b) & 1u))
        return -1;
    double ux = P[b][0] - P[a][0], uy = P[b][1] - P[a][1], L = hypot(ux, uy);
    if (!(L > 0))
        return -1;
    ux /= L, uy /= L;
    out[0] = P[a][0] + local[0] * ux - local[1] * uy;
    out[1] = P[a][1] + local[0] * uy + local[1] * ux;
    return 0;
}

int sl_gate_state(sl_gate_state_result *out, const sl_model *m, int foot, const double (*points)[2],
                  const double (*vels)[2], unsigned present, const sl_contact *con,
                  const sl_indicators *ind, int soles, sl_error *err) {
    if (!out || !m || !points || !vels || !con)
        return sl_error_set(err, SL_EINVAL, "gates", "gates: no state given");
    if (foot != SL_FOOT_LEFT && foot != SL_FOOT_RIGHT)
        return sl_error_set(err, SL_EINVAL, "contact_foot",
                            "contact foot must be \"left\" or \"right\"");
    memset(out, 0, sizeof *out);
    out->v_n = NAN;
    out->below_m = NAN;
    int hf = m->foot_segment[foot], a = m->proximal[hf], b = m->distal[hf];
    if (!((present >> a) & 1u) || !((present >> b) & 1u) || !isfinite(points[a][0]) ||
        !isfinite(points[a][1]) || !isfinite(points[b][0]) || !isfinite(points[b][1]) ||
        !isfinite(vels[a][0]) || !isfinite(vels[a][1]) || !isfinite(vels[b][0]) ||
        !isfinite(vels[b][1]))
        return sl_error_set(err, SL_EINVAL, "points",
                            "gates: the contact foot's %s and %s points are needed",
                            m->point_name[a], m->point_name[b]);
    /* the contact point Q = P2 + l1 (cos(th - beta), sin(th - beta)) */
    double loc[2] = {con->l1 * cos(con->beta), -con->l1 * sin(con->beta)}, Q[2];
    if (foot_point(Q, m, foot, points, present, loc))
        return sl_error_set(err, SL_EINVAL, "points",
                            "gates: the contact foot's %s and %s points coincide", m->point_name[a],
                            m->point_name[b]);
    /* its velocity, the hindfoot a rigid body: v_P2 + thdot x (Q - P2) */
    double rx = points[b][0] - points[a][0], ry = points[b][1] - points[a][1];
    double vrx = vels[b][0] - vels[a][0], vry = vels[b][1] - vels[a][1];
    double thdot = (rx * vry - ry * vrx) / (rx * rx + ry * ry);
    out->v_n = vels[a][1] + thdot * (Q[0] - points[a][0]);
    char msg[200];
    if (!(out->v_n < 0)) {
        out->failed |= 1u << SL_GATE_MOVING_AWAY;
        if (out->v_n > 0)
            snprintf(msg, sizeof msg,
                     "the contact foot is moving up at touchdown (%.2f m/s), so no impact can "
                     "happen",
                     out->v_n);
        else
            snprintf(msg, sizeof msg,
                     "the contact foot is not moving toward the ground at touchdown, so no "
                     "impact can happen");
        add_text(out->text, sizeof out->text, msg);
    }
    /* the lowest of the body's points and the soles' ends */
    double low = INFINITY;
    int low_p = -1, low_end = -1; /* its name written once, at the end */
    for (int p = 0; p < m->npoint && p < 32; p++)
        if (((present >> p) & 1u) && isfinite(points[p][1]) && points[p][1] < low) {
            low = points[p][1];
            low_p = p;
        }
    for (int f = 0; f < 2 * (soles != 0); f++)
        for (int e = 0; e < 2; e++) {
            double X[2];
            if (!foot_point(X, m, f, points, present, e ? m->sole[f].toe : m->sole[f].heel) &&
                X[1] < low) {
                low = X[1];
                low_end = 2 * f + e;
            }
        }
    if (low_end >= 0)
        snprintf(out->lowest, sizeof out->lowest, "%s_%s", low_end & 1 ? "toe" : "heel",
                 low_end >> 1 == SL_FOOT_RIGHT ? "r" : "l");
    else if (low_p >= 0)
        snprintf(out->lowest, sizeof out->lowest, "%s", m->point_name[low_p]);
    if (isfinite(low)) {
        out->below_m = Q[1] - low;
        if (out->below_m > SL_GATE_BELOW_TOL_M) {
            char w[40];
            words(w, sizeof w, out->lowest);
            out->failed |= 1u << SL_GATE_BELOW_GROUND;
            snprintf(msg, sizeof msg,
                     "the %s is %.0f cm below the contact point at touchdown (more than %.0f cm): "
                     "part of the body would be under the ground",
                     w, 100 * out->below_m, 100 * SL_GATE_BELOW_TOL_M);
            add_text(out->text, sizeof out->text, msg);
        }
    }
    if (ind && isfinite(ind->impulse[1]) && ind->impulse[1] < 0) {
        out->failed |= 1u << SL_GATE_NEGATIVE_IMPULSE;
        snprintf(msg, sizeof msg,
                 "the impact would pull the foot into the ground (a normal impulse of %.1f N s, "
                 "negative): these velocities do not describe a landing",
                 ind->impulse[1]);
        add_text(out->text, sizeof out->text, msg);
    }
    return SL_OK;
}
