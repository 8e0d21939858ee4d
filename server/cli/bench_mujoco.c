/* bench_mujoco.c: MuJoCo (Debian libmujoco-dev, 2.2.2) computing what one
 * full-model evaluation of the core computes of the mass matrix, timed in
 * the same run as the core for `strikelab bench`. The model is written as
 * MJCF from the core's own tree: each kept segment a body whose frame is the
 * segment's (x' proximal to distal) with its origin at the segment's point
 * on the root side, a hinge about -y (angles counter-clockwise in the x-z
 * plane, as the core's in x-y), the root segment carrying the two slides.
 * The hinges are relative angles where the core's are absolute: a change of
 * coordinates that leaves W = A M^-1 A^T unchanged, so W is compared. Built
 * without MuJoCo, it says so. */
#include "bench_mujoco.h"

#ifdef SL_HAVE_MUJOCO
#include <math.h>
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* the thread's CPU time, not the wall clock: on a shared machine another
 * job's time slices fall outside what is measured (docs/deploy.md) */
static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* the position of tree index i's origin in its MuJoCo parent's frame */
static double child_offset(const sl_model *m, const sl_tree *t, int i, int par) {
    if (t->near_point[i] != t->far_point[par])
        return 0.0; /* on the parent's root-side point */
    double L = m->seg[t->seg[par]].length;
    return t->reversed[par] ? -L : L;
}

static void write_body(FILE *f, const sl_model *m, const sl_tree *t, int i, int par, int depth) {
    const sl_segment_params *sp = &m->seg[t->seg[i]];
    double cx = sp->com[0] - (t->reversed[i] ? sp->length : 0.0), cy = sp->com[1];
    double x = par < 0 ? 0.0 : child_offset(m, t, i, par);
    fprintf(f, "%*s<body name=\"b%d\" pos=\"%.17g 0 0\">\n", depth, "", i, x);
    if (par < 0)
        fprintf(f,
                "%*s<joint name=\"x\" type=\"slide\" axis=\"1 0 0\"/>"
                "<joint name=\"z\" type=\"slide\" axis=\"0 0 1\"/>\n",
                depth + 1, "");
    fprintf(f, "%*s<joint type=\"hinge\" axis=\"0 -1 0\"/>\n", depth + 1, "");
    fprintf(f,
            "%*s<inertial pos=\"%.17g 0 %.17g\" mass=\"%.17g\" diaginertia=\"%.17g %.17g "
            "%.17g\"/>\n",
            depth + 1, "", cx, cy, sp->mass, sp->inertia, sp->inertia, sp->inertia);
    for (int k = 0; k < t->nseg; k++) /* children: the tree's, and the root's other segments */
        if (k != i && (t->parent[k] == i || (i == 0 && t->parent[k] < 0 && k > 0)))
            write_body(f, m, t, k, i, depth + 1);
    fprintf(f, "%*s</body>\n", depth, "");
}

/* the MuJoCo parent of tree index i: its tree parent, or the root segment 0 */
static int mj_parent(const sl_tree *t, int i) {
    return t->parent[i] >= 0 ? t->parent[i] : (i == 0 ? -1 : 0);
}

struct sl_bench_mj {
    mjModel *mm;
    mjData *d;
    int hf_body;
    double local[3];
    double *jac; /* A^T rows (x, y, z), then the two solved rows */
};

const char *sl_bench_mujoco_version(void) {
    static char v[16];
    int n = mj_version();
    snprintf(v, sizeof v, "%d.%d.%d", n / 100, n / 10 % 10, n % 10);
    return v;
}

void sl_bench_mujoco_close(sl_bench_mj *b) {
    if (!b)
        return;
    free(b->jac);
    if (b->d)
        mj_deleteData(b->d);
    if (b->mm)
        mj_deleteModel(b->mm);
    free(b);
}

int sl_bench_mujoco_open(sl_bench_mj **out, const sl_model *m, const sl_tree *t, const sl_state *s,
                         const sl_contact *c, sl_error *err) {
    *out = NULL;
    char path[] = "/tmp/strikelab-bench-mjXXXXXX";
    int fd = mkstemp(path);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        if (fd >= 0) {
            close(fd);
            unlink(path);
        }
        return sl_error_set(err, SL_EIO, "mujoco",
                            "could not write the MuJoCo model to /tmp: is it writable?");
    }
    fprintf(f, "<mujoco model=\"strikelab\">\n <option gravity=\"0 0 0\"/>\n <worldbody>\n");
    write_body(f, m, t, 0, -1, 2);
    fprintf(f, " </worldbody>\n</mujoco>\n");
    fclose(f);
    sl_bench_mj *b = calloc(1, sizeof *b);
    if (!b) {
        unlink(path);
        return sl_error_set(err, SL_ENOMEM, "mujoco", "out of memory");
    }
    char msg[1000] = "";
    b->mm = mj_loadXML(path, NULL, msg, sizeof msg);
    unlink(path);
    if (!b->mm) {
        sl_bench_mujoco_close(b);
        return sl_error_set(err, SL_EINVAL, "mujoco", "MuJoCo refused the model: %s", msg);
    }
    mjModel *mm = b->mm;
    b->d = mj_makeData(mm);
    b->jac = calloc((size_t)(5 * mm->nv), sizeof *b->jac);
    if (!b->d || !b->jac) {
        sl_bench_mujoco_close(b);
        return sl_error_set(err, SL_ENOMEM, "mujoco", "MuJoCo could not allocate its data");
    }
    /* the state: slides at the root point, hinges relative to the MuJoCo
     * parent; bodies are numbered in the order written (depth first) */
    b->d->qpos[0] = s->q[0];
    b->d->qpos[1] = s->q[1];
    int hf = t->tree_of_seg[m->foot_segment[0]];
    b->hf_body = -1;
    for (int bi = 1; bi < mm->nbody; bi++) {
        const char *nm = mj_id2name(mm, mjOBJ_BODY, bi);
        int i = nm ? (int)strtol(nm + 1, NULL, 10) : 0, p = mj_parent(t, i);
        int jnt = mm->body_jntadr[bi] + (p < 0 ? 2 : 0);
        b->d->qpos[mm->jnt_qposadr[jnt]] = s->q[2 + i] - (p < 0 ? 0.0 : s->q[2 + p]);
        if (i == hf)
            b->hf_body = bi;
    }
    if (b->hf_body < 0) {
        sl_bench_mujoco_close(b);
        return sl_error_set(err, SL_EINVAL, "mujoco", "the contact hindfoot has no MuJoCo body");
    }
    b->local[0] = c->l1 * cos(c->beta);
    b->local[1] = 0.0;
    b->local[2] = -c->l1 * sin(c->beta);
    *out = b;
    return SL_OK;
}

double sl_bench_mujoco_time(sl_bench_mj *b, int reps, const double w_ours[2][2], double *w_rel) {
    mjModel *mm = b->mm;
    mjData *d = b->d;
    int nv = mm->nv;
    double *ax = b->jac, *az = b->jac + 2 * nv, *sx = b->jac + 3 * nv, *sz = b->jac + 4 * nv;
    double W[2][2] = {{0, 0}, {0, 0}};
    double t0 = now_ns();
    for (int k = 0; k < reps; k++) {
        mj_kinematics(mm, d);
        mj_comPos(mm, d);
        mj_crb(mm, d);
        mj_factorM(mm, d);
        double pt[3];
        mju_mulMatVec(pt, d->xmat + 9 * b->hf_body, b->local, 3, 3);
        mju_addTo(pt, d->xpos + 3 * b->hf_body, 3);
        mj_jac(mm, d, b->jac, NULL, pt, b->hf_body);
        mju_copy(sx, ax, nv);
        mju_copy(sz, az, nv);
        mj_solveM(mm, d, sx, sx, 1);
        mj_solveM(mm, d, sz, sz, 1);
        W[0][0] = mju_dot(ax, sx, nv);
        W[0][1] = W[1][0] = mju_dot(ax, sz, nv);
        W[1][1] = mju_dot(az, sz, nv);
    }
    double ns = (now_ns() - t0) / reps;
    double rel = 0.0, scale = fmax(fabs(w_ours[0][0]), fabs(w_ours[1][1]));
    for (int a = 0; a < 2; a++)
        for (int k = 0; k < 2; k++)
            rel = fmax(rel, fabs(W[a][k] - w_ours[a][k]) / scale);
    *w_rel = rel;
    return ns;
}
#else
struct sl_bench_mj {
    int unused;
};

const char *sl_bench_mujoco_version(void) {
    return "";
}

int sl_bench_mujoco_open(sl_bench_mj **out, const sl_model *m, const sl_tree *t, const sl_state *s,
                         const sl_contact *c, sl_error *err) {
    (void)m, (void)t, (void)s, (void)c;
    *out = NULL;
    return sl_error_set(err, SL_ENOTFOUND, "mujoco",
                        "built without MuJoCo (Debian libmujoco-dev was not installed when "
                        "configured): no MuJoCo comparison");
}

double sl_bench_mujoco_time(sl_bench_mj *b, int reps, const double w_ours[2][2], double *w_rel) {
    (void)b, (void)reps, (void)w_ours;
    *w_rel = 0.0;
    return 0.0;
}

void sl_bench_mujoco_close(sl_bench_mj *b) {
    (void)b;
}
#endif
