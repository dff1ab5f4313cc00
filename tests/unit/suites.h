/*
 * suites.h: every unit-test suite of swashgap, registered in main.c's table.
 */
#ifndef SWASHGAP_TEST_SUITES_H
#define SWASHGAP_TEST_SUITES_H

#include <check.h>

Suite *fluid_suite(void);
Suite *grid_suite(void);
Suite *reynolds_suite(void);
Suite *piston_gap_suite(void);
Suite *slipper_gap_suite(void);
Suite *block_gap_suite(void);
Suite *cavitation_suite(void);
Suite *thermal_suite(void);
Suite *convergence_suite(void);
Suite *motion_suite(void);
Suite *cycle_suite(void);
Suite *sparse_suite(void);
Suite *cycle_loads_suite(void);
Suite *case_suite(void);
Suite *case_matrix_suite(void);
Suite *run_suite(void);
Suite *cli_suite(void);
Suite *kinematics_suite(void);
Suite *valve_plate_suite(void);
Suite *chamber_suite(void);
Suite *deflection_suite(void);
Suite *deflection_couple_suite(void);
Suite *gap_elastic_suite(void);
Suite *gap_contact_suite(void);
Suite *krylov_vectors_suite(void);
Suite *cycle_case_suite(void);
Suite *store_suite(void);
Suite *service_json_suite(void);
Suite *auth_suite(void);
Suite *subproc_suite(void);
Suite *input_suite(void);
Suite *openapi_suite(void);
Suite *api_suite(void);       /* tests/integration: the real daemon */
Suite *faults_suite(void);    /* tests/integration: kill -9 and friends */
Suite *web_suite(void);       /* tests/integration: the results page */
Suite *slurm_suite(void);     /* tests/integration: on a real Slurm */
Suite *http_suite(void);      /* tests/integration: strict HTTP */
Suite *admission_suite(void); /* tests/integration: limits, retention */
Suite *floods_suite(void);    /* tests/integration: floods, stuck workers */
Suite *studies_suite(void);   /* tests/integration: studies, owners */
Suite *hostile_suite(void);   /* tests/integration: issue 9's input */
Suite *matrices_suite(void);  /* tests/integration: influence matrices */
Suite *slipper_matrix_suite(void); /* tests/integration: the slipper's */
Suite *full_disk_suite(void);      /* tests/integration: a real full disk */

#endif
