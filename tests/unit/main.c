/*
 * main.c: the unit-test runner. Every suite is one row of the table below;
 * Check runs each test in its own process (CK_FORK) with a timeout, so a
 * crash or a hang fails one test, not the run. The last line printed is
 * Check's summary.
 *   build/test_unit [SUITE...]   run only the named suites
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "suites.h"

static const struct {
    const char *name;
    Suite *(*make)(void);
} suites[] = {
    {"fluid", fluid_suite},
    {"grid", grid_suite},
    {"reynolds", reynolds_suite},
    {"sparse", sparse_suite},
    {"piston_gap", piston_gap_suite},
    {"slipper_gap", slipper_gap_suite},
    {"block_gap", block_gap_suite},
    {"cavitation", cavitation_suite},
    {"thermal", thermal_suite},
    {"convergence", convergence_suite},
    {"motion", motion_suite},
    {"cycle", cycle_suite},
    {"cycle_loads", cycle_loads_suite},
    {"case", case_suite},
    {"case_matrix", case_matrix_suite},
    {"run", run_suite},
    {"cli", cli_suite},
    {"kinematics", kinematics_suite},
    {"valve_plate", valve_plate_suite},
    {"chamber", chamber_suite},
    {"deflection", deflection_suite},
    {"deflection_couple", deflection_couple_suite},
    {"gap_elastic", gap_elastic_suite},
    {"gap_contact", gap_contact_suite},
    {"krylov_vectors", krylov_vectors_suite},
    {"cycle_case", cycle_case_suite},
    {"store", store_suite},
    {"service_json", service_json_suite},
    {"auth", auth_suite},
    {"subproc", subproc_suite},
    {"input", input_suite},
    {"openapi", openapi_suite},
    {"api", api_suite},
    {"faults", faults_suite},
    {"web", web_suite},
    {"hostile", hostile_suite},
    {"matrices", matrices_suite},
    {"slipper_matrix", slipper_matrix_suite},
    {"slurm", slurm_suite},
    {"http", http_suite},
    {"admission", admission_suite},
    {"floods", floods_suite},
    {"studies", studies_suite},
    {"full_disk", full_disk_suite},
};

int main(int argc, char **argv)
{
    SRunner *sr = NULL;
    size_t k;
    int failed, a;

    for (k = 0; k < sizeof(suites) / sizeof(suites[0]); k++) {
        int wanted = argc < 2;

        for (a = 1; a < argc; a++)
            if (strcmp(argv[a], suites[k].name) == 0)
                wanted = 1;
        if (!wanted)
            continue;
        if (!sr)
            sr = srunner_create(suites[k].make());
        else
            srunner_add_suite(sr, suites[k].make());
    }
    if (!sr) {
        fprintf(stderr, "no such suite\n");
        return 2;
    }
    srunner_run_all(sr, CK_NORMAL);
    failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
