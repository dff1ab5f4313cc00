/*
 * bench_elastic.c: what elastic faces cost a cycle (a benchmark: it
 * prints figures and never fails on speed).
 *
 * The fixed case tests/bench/gentle-elastic.json is the reference pump on
 * short grids (16x8, 16x6, 48x12, 2 degree steps), isothermal, without
 * piezoviscosity, two revolutions of the paper's protocol from a 5 um
 * block film, with machine.deformation on and the block's face and the
 * valve plate ten times as stiff as steel (docs/validation.md: a
 * reference variant that runs with deformation on; its coupling is weak,
 * gap_elastic.h's GAP_ELASTIC_WEAK). tests/bench/gentle-elastic-steel.json
 * is the same with a steel block and valve plate (strongly coupled; `make
 * bench-elastic` runs both). Each round runs it
 * rigid, with the coupled solve by Newton (the default) and by the
 * relaxed fixed point (gap_elastic.h), interleaved so that the machine's
 * noise hits the three alike, and prints each one's wall time, its film
 * solves and the ratios to the rigid run of the same round (issue 13's
 * goal: at most 2). A run that fails is reported with its reason.
 *   build/bench_elastic [CASE.json] [ROUNDS]   (default: the tree's, 3)
 * Single-threaded: the figures are one core's.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case_model.h"
#include "solver/cycle.h"
#include "tests/unit/testrepo.h"

enum coupling { RIGID, NEWTON, FIXED_POINT };

static const char *const label[3] = {"rigid", "Newton", "fixed point"};

/* One run of m; its wall time into *wall_s. Returns 0 or 1 (failed). */
static int run(const struct case_model *m, enum coupling how, double *wall_s)
{
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result res;
    struct fluid fl;
    const struct cycle_summary *s = &res.sum;
    char msg[512];
    int rc;

    case_model_cycle(m, &mc, &op, &nu);
    case_model_fluid(m, &fl);
    /* the case's elastic gaps (case_model_cycle(), CYCLE_ELASTIC_*), or
     * none */
    if (how == RIGID)
        mc.elastic = 0;
    mc.slipper_elastic.fixed_point = mc.block_elastic.fixed_point =
        how == FIXED_POINT;
    memset(&res, 0, sizeof(res));
    rc = cycle_run(&mc, &op, &fl, &nu, NULL, NULL, &res, msg, sizeof(msg));
    if (rc) {
        printf("  %-12s failed: %s\n", label[how], msg);
        cycle_result_free(&res);
        return 1;
    }
    printf("  %-12s %7.2f s  gap solves %6ld %6ld  film solves %6ld %6ld  "
           "Q_Se %.3f l/min  M_S* %.2f Nm\n",
           label[how], s->wall_total_s, s->gap_solves[1], s->gap_solves[2],
           how == RIGID ? s->gap_solves[1] : s->deflection_solves[1],
           how == RIGID ? s->gap_solves[2] : s->deflection_solves[2],
           s->Q_Se_m3_s * 6e4, s->M_S_Nm);
    *wall_s = s->wall_total_s;
    cycle_result_free(&res);
    return 0;
}

int main(int argc, char **argv)
{
    char path_buf[4096];
    const char *path = argc > 1 ? argv[1] : NULL;
    int rounds = argc > 2 ? (int)strtol(argv[2], NULL, 10) : 3, r, k;
    struct case_model m;
    struct api_errors e;
    size_t len = 0;
    char *json;

    if (!path) {
        if (test_repo_path(path_buf, sizeof(path_buf),
                           "tests/bench/gentle-elastic.json")) {
            fprintf(stderr, "bench_elastic: cannot find the source tree\n");
            return 1;
        }
        path = path_buf;
    }
    json = test_read_file(path, &len);
    if (!json) {
        fprintf(stderr, "bench_elastic: cannot read %s\n", path);
        return 1;
    }
    if (case_model_parse(json, len, &m, &e) != API_OK) {
        fprintf(stderr, "bench_elastic: %s: %s: %s\n", path,
                e.n ? e.e[0].pointer : "-", e.n ? e.e[0].detail : "-");
        free(json);
        return 1;
    }
    free(json);
    printf("bench_elastic: %s, %d rounds (goal: elastic at most 2x rigid)\n",
           path, rounds);
    for (r = 1; r <= rounds; r++) {
        double t[3] = {0.0, 0.0, 0.0};
        int failed[3];

        printf("round %d\n", r);
        for (k = RIGID; k <= FIXED_POINT; k++)
            failed[k] = run(&m, (enum coupling)k, &t[k]);
        if (!failed[RIGID])
            printf("  over rigid: Newton %.2f, fixed point %.2f\n",
                   failed[NEWTON] ? 0.0 : t[NEWTON] / t[RIGID],
                   failed[FIXED_POINT] ? 0.0 : t[FIXED_POINT] / t[RIGID]);
    }
    return 0;
}
