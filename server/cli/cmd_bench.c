/* cmd_bench.c: `strikelab bench [--json] [--quick]`: speed of the indicator
 * core, measured in this run against a plain baseline measured in the same
 * run (strikelab/reference.h: dense M as a sum over bodies, explicit
 * inverses, everything recomputed for every contact point).
 *   eval_ns   one evaluation from the 13 points: state, M, factor, every
 *             indicator with qdot_plus; the variant's tree is built once
 *             (it depends on the variant and the foot, not on the strike:
 *             the "compiled model"), per variant
 *   chain_ns  the same from scratch (model check and tree build included),
 *             as one POST /api/v1/evaluate does it
 *   sweep_ms  101 SI x 30 strikes x 5 variants, M factored once per strike
 *   mujoco    where built with MuJoCo (bench_mujoco.c): MuJoCo's ns for M,
 *             its factor and A M^-1 A^T of the full model in one of the same
 *             strikes, and the core's full eval as a ratio of it
 * Each figure is the median of several repetitions, in the thread's CPU
 * time (CLOCK_THREAD_CPUTIME_ID). */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_mujoco.h"
#include "commands.h"
#include "strikelab/lists.h"
#include "strikelab/model.h"
#include "strikelab/pipeline.h"
#include "strikelab/reference.h"

#define NVAR 5
#define NSTRIKE 30
#define NSI 101

static const char *const variants[NVAR] = {SL_LIST_VARIANT(SL_LIST_AT)};
static volatile double sink;

/* the thread's CPU time, not the wall clock: on a shared machine another
 * job's time slices fall outside what is measured (docs/deploy.md) */
static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *x, int n) {
    qsort(x, (size_t)n, sizeof *x, cmp_double);
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* 30 strikes: the RFS and FFS example postures with seeded perturbations of
 * every angle (+-4 deg) and rate (+-0.3 rad/s). */
typedef struct {
    double pts[SL_NPOINT][2], vel[SL_NPOINT][2];
    double si;
} strike;

static unsigned long long rng = 0x9E3779B97F4A7C15ull;
/* the OR of every core call's error code: a failed call makes the figures
 * meaningless, so the bench says so and fails (checked once, at the end, to
 * keep the timed loops as they were) */
static int bench_fail;
static double uniform(void) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void make_strikes(strike *s, const sl_model *m) {
    for (int k = 0; k < NSTRIKE; k++) {
        sl_posture p;
        bench_fail |= sl_posture_example(&p, k % 2 ? "FFS" : "RFS", SL_FOOT_LEFT, NULL);
        for (int g = 0; g < SL_NSEG; g++) {
            p.angle_deg[g] += 8.0 * (uniform() - 0.5);
            p.rate[g] += 0.6 * (uniform() - 0.5);
        }
        bench_fail |= sl_posture_points(s[k].pts, s[k].vel, m, &p, NULL);
        s[k].si = k % 2 ? 0.73 : 0.15;
    }
}

typedef struct {
    double eval_ns[NVAR], chain_ns[NVAR], sweep_ms;
} figures;

enum { MODE_FAST, MODE_CHAIN, MODE_BASELINE };

static double time_eval(const sl_model *m, const sl_variant *v, const strike *s, int reps,
                        int mode) {
    sl_contact c;
    bench_fail |= sl_sole_contact(&c, &m->sole[0], s->si, NULL);
    int hf = m->foot_segment[0];
    sl_tree t;
    bench_fail |= sl_tree_build(&t, m, v, m->proximal[hf], NULL);
    double t0 = now_ns();
    for (int r = 0; r < reps; r++) {
        sl_indicators out;
        sl_state st;
        if (mode == MODE_CHAIN) {
            bench_fail |= sl_evaluate_points(&out, m, v, SL_FOOT_LEFT, s->pts, s->vel, &c, NULL);
        } else if (mode == MODE_FAST) {
            sl_strike_prep p;
            bench_fail |= sl_kin_state_from_points(&st, &t, m, s->pts, s->vel, NULL);
            bench_fail |= sl_ind_prepare(&p, &t, m, &st, hf, NULL);
            bench_fail |= sl_ind_at_contact(&out, &p, &c, 1, NULL);
        } else {
            bench_fail |= sl_kin_state_from_points(&st, &t, m, s->pts, s->vel, NULL);
            bench_fail |= sl_ref_indicators(&out, NULL, NULL, &t, m, &st, hf, &c, NULL);
        }
        sink += out.Tc;
    }
    return (now_ns() - t0) / reps;
}

static double time_sweep(const sl_model *m, const sl_variant *v, const strike *s, const double *si,
                         int baseline) {
    static sl_indicators rows[NSI];
    int hf = m->foot_segment[0];
    sl_tree trees[NVAR];
    for (int j = 0; j < NVAR; j++)
        bench_fail |= sl_tree_build(&trees[j], m, &v[j], m->proximal[hf], NULL);
    double t0 = now_ns();
    for (int k = 0; k < NSTRIKE; k++)
        for (int j = 0; j < NVAR; j++) {
            const sl_tree *t = &trees[j];
            sl_state st;
            bench_fail |= sl_kin_state_from_points(&st, t, m, s[k].pts, s[k].vel, NULL);
            if (!baseline) {
                sl_strike_prep p;
                bench_fail |= sl_ind_prepare(&p, t, m, &st, hf, NULL);
                bench_fail |= sl_sweep_run(rows, &p, &m->sole[0], si, NSI, NULL);
            } else {
                for (int i = 0; i < NSI; i++) {
                    sl_contact c;
                    bench_fail |= sl_sole_contact(&c, &m->sole[0], si[i], NULL);
                    bench_fail |= sl_ref_indicators(&rows[i], NULL, NULL, t, m, &st, hf, &c, NULL);
                }
            }
            sink += rows[NSI / 2].Tc;
        }
    return (now_ns() - t0) / 1e6;
}

static void measure(figures *f, const sl_model *m, const sl_variant *v, const strike *s,
                    const double *si, int baseline, int quick) {
    enum { REPS = 7 };
    double x[REPS];
    int inner = baseline ? 2000 : 20000;
    if (quick)
        inner /= 20;
    for (int j = 0; j < NVAR; j++) {
        for (int r = 0; r < REPS; r++)
            x[r] = time_eval(m, &v[j], &s[r % 2], inner, baseline ? MODE_BASELINE : MODE_FAST);
        f->eval_ns[j] = median(x, REPS);
        f->chain_ns[j] = 0.0;
        if (baseline)
            continue;
        for (int r = 0; r < REPS; r++)
            x[r] = time_eval(m, &v[j], &s[r % 2], inner, MODE_CHAIN);
        f->chain_ns[j] = median(x, REPS);
    }
    int sweeps = baseline || quick ? 3 : REPS;
    for (int r = 0; r < sweeps; r++)
        x[r] = time_sweep(m, v, s, si, baseline);
    f->sweep_ms = median(x, sweeps);
}

int sl_cmd_bench(int argc, char **argv) {
    int json = 0, quick = 0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--json"))
            json = 1;
        else if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else {
            fprintf(stderr, "usage: strikelab bench [--json] [--quick]\n");
            return 2;
        }
    }
    sl_model m;
    sl_model_default(&m);
    sl_variant v[NVAR];
    for (int j = 0; j < NVAR; j++)
        bench_fail |= sl_variant_builtin(&v[j], &m, variants[j], SL_FOOT_LEFT, NULL);
    static strike s[NSTRIKE];
    make_strikes(s, &m);
    double si[NSI];
    for (int i = 0; i < NSI; i++)
        si[i] = i * 0.01;

    /* warm up: let the core's clock and caches settle before measuring */
    double until = now_ns() + (quick ? 2e7 : 3e8);
    while (now_ns() < until)
        time_eval(&m, &v[0], &s[0], 1000, MODE_FAST);

    figures fast, base;
    measure(&fast, &m, v, s, si, 0, quick);
    measure(&base, &m, v, s, si, 1, quick);
    /* MuJoCo on the full model, strike 0 at SI 0.15, right after the core */
    double mj_ns = 0.0, mj_w = 0.0, mj_core_ns = 0.0;
    sl_error mj_err = {0};
    {
        sl_tree t;
        sl_state st;
        sl_strike_prep p;
        sl_contact c;
        sl_indicators out;
        int hf = m.foot_segment[0];
        bench_fail |= sl_tree_build(&t, &m, &v[0], m.proximal[hf], NULL);
        bench_fail |= sl_kin_state_from_points(&st, &t, &m, s[0].pts, s[0].vel, NULL);
        bench_fail |= sl_ind_prepare(&p, &t, &m, &st, hf, NULL);
        bench_fail |= sl_sole_contact(&c, &m.sole[0], s[0].si, NULL);
        bench_fail |= sl_ind_at_contact(&out, &p, &c, 1, NULL);
        /* the core's full eval and MuJoCo in turns, so the machine's
         * changing speed (other jobs) falls on both alike */
        sl_bench_mj *mj = NULL;
        if (!bench_fail && sl_bench_mujoco_open(&mj, &m, &t, &st, &c, &mj_err) == SL_OK) {
            enum { TURNS = 7 };
            double core[TURNS], theirs[TURNS];
            int reps = quick ? 200 : 4000;
            for (int r = 0; r < TURNS; r++) {
                core[r] = time_eval(&m, &v[0], &s[0], reps, MODE_FAST);
                theirs[r] = sl_bench_mujoco_time(mj, reps, (const double(*)[2])out.W, &mj_w);
            }
            mj_core_ns = median(core, TURNS);
            mj_ns = median(theirs, TURNS);
            sl_bench_mujoco_close(mj);
        }
    }
    if (bench_fail) {
        fprintf(stderr,
                "strikelab bench: a core call failed on the benchmark's own strikes "
                "(%s): no figures\n",
                sl_status_name(bench_fail));
        return 1;
    }

    if (json) {
        cJSON *o = cJSON_CreateObject();
        cJSON *e = cJSON_AddObjectToObject(o, "eval_ns");
        cJSON *ch = cJSON_AddObjectToObject(o, "chain_ns");
        cJSON *b = cJSON_AddObjectToObject(o, "baseline");
        cJSON *be = cJSON_AddObjectToObject(b, "eval_ns");
        cJSON *ratio = cJSON_AddObjectToObject(o, "ratio");
        cJSON *re = cJSON_AddObjectToObject(ratio, "eval");
        for (int j = 0; j < NVAR; j++) {
            cJSON_AddNumberToObject(e, variants[j], round(fast.eval_ns[j]));
            cJSON_AddNumberToObject(ch, variants[j], round(fast.chain_ns[j]));
            cJSON_AddNumberToObject(be, variants[j], round(base.eval_ns[j]));
            cJSON_AddNumberToObject(re, variants[j], base.eval_ns[j] / fast.eval_ns[j]);
        }
        cJSON_AddNumberToObject(o, "sweep_ms", fast.sweep_ms);
        cJSON_AddNumberToObject(b, "sweep_ms", base.sweep_ms);
        cJSON_AddNumberToObject(ratio, "sweep", base.sweep_ms / fast.sweep_ms);
        cJSON_AddStringToObject(o, "sweep_shape", "101 SI x 30 strikes x 5 variants");
        cJSON *mj = cJSON_AddObjectToObject(o, "mujoco");
        if (mj_ns > 0.0) {
            cJSON_AddNumberToObject(mj, "ns", round(mj_ns));
            cJSON_AddStringToObject(mj, "version", sl_bench_mujoco_version());
            cJSON_AddNumberToObject(mj, "core_ns", round(mj_core_ns));
            cJSON_AddNumberToObject(mj, "ratio", mj_core_ns / mj_ns);
            cJSON_AddNumberToObject(mj, "w_rel_diff", mj_w);
        } else {
            cJSON_AddStringToObject(mj, "absent", mj_err.message);
        }
        cJSON_AddStringToObject(o, "core_version", sl_core_version());
        char *txt = cJSON_Print(o);
        puts(txt ? txt : "{}");
        free(txt);
        cJSON_Delete(o);
        return 0;
    }
    printf("strikelab %s core benchmark (one core, medians of thread CPU time)\n\n",
           sl_core_version());
    printf("%-8s %11s %14s %8s %16s\n", "variant", "eval (ns)", "baseline (ns)", "ratio",
           "from scratch (ns)");
    for (int j = 0; j < NVAR; j++)
        printf("%-8s %11.0f %14.0f %7.1fx %16.0f\n", variants[j], fast.eval_ns[j], base.eval_ns[j],
               base.eval_ns[j] / fast.eval_ns[j], fast.chain_ns[j]);
    printf("\neval: 13 points -> state, M, LTDL factor, every indicator and qdot_plus, with the\n"
           "variant's tree built once; from scratch adds the model check and the tree build.\n");
    printf("\nsweep 101 SI x 30 strikes x 5 variants: %.3f ms (baseline %.1f ms, %.0fx)\n",
           fast.sweep_ms, base.sweep_ms, base.sweep_ms / fast.sweep_ms);
    if (mj_ns > 0.0)
        printf("\nMuJoCo %s (positions, M, its factor, A M^-1 A^T), full model: %.0f ns; the "
               "core's full eval in turns with it %.0f ns: ratio %.2f (W agrees to %.1e)\n",
               sl_bench_mujoco_version(), mj_ns, mj_core_ns, mj_core_ns / mj_ns, mj_w);
    else
        printf("\nMuJoCo: absent (%s)\n", mj_err.message);
    printf("targets: full eval < 1000 ns, sweep < 2 ms, MuJoCo ratio <= 0.25\n");
    return 0;
}
