/*
 * case_check.h: the checks of a case that involve more than one field:
 * which parts an analysis needs, geometry that must be ordered (radii,
 * port arcs), states that must leave the film open, array lengths tied to
 * the number of pistons, and grids that must resolve the geometry.
 */
#ifndef SWASHGAP_CASE_CHECK_H
#define SWASHGAP_CASE_CHECK_H

#include "case_model.h"

/* Adds to err an error for every cross-field rule m breaks, each at the
 * JSON pointer of the field to change, with a message that names the
 * other field. Values that failed their own check (NaN, SPEC_BAD_INT) are
 * skipped, so one mistake is reported once. */
void case_check(const struct case_model *m, struct api_errors *err);

#endif
