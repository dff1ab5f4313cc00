/*
 * bench_cycle.c: what a cycle of the whole machine costs (a benchmark: it
 * prints figures and never fails on speed).
 *
 * The reference case (api/examples/reference-75cc.json) exactly as it is
 * written (0.5 degree steps, thermal films, its grids and tolerances) but
 * for exactly three revolutions with the block's true dynamics from the
 * start (the paper's protocol: no settling speed-up, no periodicity
 * test): the figure issue 3 asks for. It prints the wall time, its split by
 * part (piston, slipper, block gap evaluations with their Newton iterations,
 * chamber ODE, the rest), what each part did (gap solves, Newton iterations)
 * and the time per gap solve; then the same three revolutions isothermal, so
 * that the share of the energy equation is measured in the same run; then
 * both again with the faces of the slipper and block gaps elastic
 * (machine.deformation on, its default materials), with the film solves
 * their coupled solves took, against the rigid runs of the same process
 * (issue 13's goal: at most twice the rigid cycle), and thermal once more
 * with only the block's faces elastic (machine.deformation.gaps "block":
 * the half-space slipper does not get through the reference's
 * revolutions),
 * then with every face elastic and the slipper's and the plate's moduli
 * five times their defaults (where it does), and last with every face
 * elastic at the default moduli on a fluid whose pressure coefficient
 * of viscosity is 8e-9 1/Pa instead of 1.7e-8, where it does, against
 * the rigid run of that fluid. A deformed run that fails is reported with
 * its reason and does not fail the benchmark.
 *   build/bench_cycle [CASE.json]   (default: the source tree's)
 * Single-threaded: the figures are one core's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/case_model.h"
#include "solver/cycle.h"
#include "tests/unit/testrepo.h"

static int run(const char *label, const struct case_model *m, int thermal,
               double *wall_s)
{
    static const char *part[3] = {"piston", "slipper", "block"};
    struct cycle_machine mc;
    struct cycle_operating op;
    struct cycle_numerics nu;
    struct cycle_result res;
    struct fluid fl;
    const struct cycle_summary *s = &res.sum;
    char msg[512];
    double rest;
    int rc, g;

    case_model_cycle(m, &mc, &op, &nu);
    case_model_fluid(m, &fl);
    nu.film.thermal = thermal;
    /* the paper's protocol: exactly three revolutions from the initial
     * films, no speed-up, no test of periodicity */
    nu.protocol = CYCLE_PROTOCOL_PAPER;
    nu.revolutions_min = 3;
    nu.revolutions_max = 3;
    memset(&res, 0, sizeof(res));
    rc = cycle_run(&mc, &op, &fl, &nu, NULL, NULL, &res, msg, sizeof(msg));
    if (rc) {
        fprintf(mc.elastic ? stdout : stderr,
                "bench_cycle: %s run failed: %s\n", label, msg);
        cycle_result_free(&res);
        return 1;
    }
    rest = s->wall_total_s - s->wall_s[0] - s->wall_s[1] - s->wall_s[2] -
           s->wall_s[3];
    printf("%s: 3 revolutions, %d steps of %.2f deg: %.1f s wall "
           "(%.1f s a revolution)\n",
           label, s->steps, nu.step_rad * 180.0 / M_PI, s->wall_total_s,
           s->wall_total_s / 3.0);
    printf("  %-8s %8s %6s %10s %10s %12s\n", "part", "wall s", "share",
           "gap solves", "Newton it", "ms a solve");
    for (g = 0; g < 3; g++)
        printf("  %-8s %8.2f %5.1f%% %10ld %10ld %12.3f\n", part[g],
               s->wall_s[g], 100.0 * s->wall_s[g] / s->wall_total_s,
               s->gap_solves[g], s->newton_iterations[g],
               s->gap_solves[g] ? 1e3 * s->wall_s[g] / s->gap_solves[g] : 0.0);
    printf("  %-8s %8.2f %5.1f%%   (%ld CVODE steps)\n", "chamber",
           s->wall_s[3], 100.0 * s->wall_s[3] / s->wall_total_s,
           s->chamber_steps);
    printf("  %-8s %8.2f %5.1f%%   (ARKODE %ld steps, %ld right-hand "
           "sides; recording)\n",
           "rest", rest, 100.0 * rest / s->wall_total_s, s->ode_steps,
           s->ode_rhs);
    printf("  after 3 revolutions: Q_Se %.3f l/min, M_S* %.2f Nm, P_S* %.2f "
           "kW, periodicity residual %.3g\n",
           s->Q_Se_m3_s * 6e4, s->M_S_Nm, s->P_S_W / 1e3, s->periodic_residual);
    if (mc.elastic)
        printf("  coupled film solves: slipper %ld (%.2f a gap solve), block "
               "%ld (%.2f a gap solve)\n",
               s->deflection_solves[1],
               s->gap_solves[1]
                   ? (double)s->deflection_solves[1] / (double)s->gap_solves[1]
                   : 0.0,
               s->deflection_solves[2],
               s->gap_solves[2]
                   ? (double)s->deflection_solves[2] / (double)s->gap_solves[2]
                   : 0.0);
    *wall_s = s->wall_total_s;
    cycle_result_free(&res);
    return 0;
}

int main(int argc, char **argv)
{
    char ref[4096];
    const char *path = argv[1];
    struct case_model m;
    struct case_deformation parsed;
    struct api_errors e;
    size_t len = 0;
    char *json;
    double rigid[2] = {0.0, 0.0}, soft[2] = {0.0, 0.0};
    int rc, k;

    /* the reference case of the source tree, wherever this is started */
    if (argc < 2) {
        if (test_repo_path(ref, sizeof(ref),
                           "api/examples/reference-75cc.json")) {
            fprintf(stderr, "bench_cycle: cannot find the source tree\n");
            return 1;
        }
        path = ref;
    }
    json = test_read_file(path, &len);

    if (!json) {
        fprintf(stderr, "bench_cycle: cannot read %s\n", path);
        return 1;
    }
    rc = case_model_parse(json, len, &m, &e);
    free(json);
    if (rc != API_OK) {
        fprintf(stderr, "bench_cycle: %s: %s: %s\n", path,
                e.n ? e.e[0].pointer : "-", e.n ? e.e[0].detail : "-");
        return 1;
    }
    parsed = m.machine.deformation; /* its default materials */
    printf("bench_cycle: %s (goal: thermal under 20 s on one core)\n", path);
    rc = run("thermal", &m, 1, &rigid[0]);
    rc |= run("isothermal", &m, 0, &rigid[1]);
    m.machine.deformation.enabled = 1;
    for (k = 0; k < 2; k++)
        if (run(k ? "isothermal, elastic faces" : "thermal, elastic faces", &m,
                !k, &soft[k]) == 0)
            printf("  elastic over rigid: %.2f (goal: at most 2)\n",
                   soft[k] / rigid[k]);
    /* the block's faces alone elastic (machine.deformation.gaps
     * "block"): the half-space slipper stops the runs above
     * (docs/validation.md) */
    m.machine.deformation.gaps = CASE_DEFORM_BLOCK;
    if (run("thermal, elastic block (gaps \"block\")", &m, 1, &soft[0]) == 0)
        printf("  elastic over rigid: %.2f (goal: at most 2)\n",
               soft[0] / rigid[0]);
    /* every face elastic at the reference's fluid, the slipper's and the
     * plate's faces five times as stiff as the default half-spaces: the
     * least that gets the slipper through the three revolutions
     * (docs/validation.md, "How stiff the slipper has to be") */
    m.machine.deformation.gaps = CASE_DEFORM_BOTH;
    m.machine.deformation.slipper_young_modulus_Pa =
        5.0 * parsed.slipper_young_modulus_Pa;
    m.machine.deformation.swash_plate_young_modulus_Pa =
        5.0 * parsed.swash_plate_young_modulus_Pa;
    if (run("thermal, every face elastic (the slipper's moduli x 5)", &m, 1,
            &soft[0]) == 0)
        printf("  elastic over rigid: %.2f (goal: at most 2)\n",
               soft[0] / rigid[0]);
    /* every face elastic, with the fluid's pressure coefficient of
     * viscosity at 8e-9 1/Pa, where the slipper's piezoviscous rim lets
     * its coupled solve through (docs/validation.md, "What stops it"):
     * against the rigid run of the same fluid */
    m.fluid.alpha_p_1_Pa = 8e-9;
    m.machine.deformation.enabled = 0;
    rc |= run("thermal, alpha_p 8e-9", &m, 1, &rigid[0]);
    m.machine.deformation = parsed;
    m.machine.deformation.enabled = 1;
    if (run("thermal, alpha_p 8e-9, elastic faces", &m, 1, &soft[0]) == 0)
        printf("  elastic over rigid: %.2f (goal: at most 2)\n",
               soft[0] / rigid[0]);
    return rc;
}
