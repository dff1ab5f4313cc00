/*
 * test_case.c: the case format: syntax errors with their position, field
 * errors by JSON pointer (types, unknown keys, ranges, huge numbers),
 * cross-field checks, canonical form and its idempotence, the document
 * order and the cap of the errors, the strict syntax check against cJSON,
 * every key documented, and out-of-memory at every allocation; for a
 * cycle case the range of every field it adds, every check across its
 * fields, and its defaults.
 */
#include <check.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/case.h"
#include "api/case_model.h"
#include "api/json_syntax.h"
#include "api/spec.h"
#include "suites.h"
#include "testcase.h"
#include "testrepo.h"

/* ---- syntax -------------------------------------------------------------- */

static void expect_syntax(const char *text, int line, int column,
                          const char *reason)
{
    struct api_errors e;
    char *canonical = (char *)1;

    ck_assert_int_eq(case_validate(text, strlen(text), &canonical, &e),
                     API_EINVALID);
    ck_assert_ptr_null(canonical);
    ck_assert_int_eq(e.syntax, 1);
    ck_assert_msg(e.line == line && e.column == column,
                  "%s: at %d:%d, want %d:%d (%s)", text, e.line, e.column, line,
                  column, e.detail);
    ck_assert_msg(strstr(e.detail, reason), "reason \"%s\", want \"%s\"",
                  e.detail, reason);
}

START_TEST(malformed_json_reports_position)
{
    struct api_errors e;
    const char *t = "{\n  \"name\": \"x\",\n  \"analysis\" \"gap\"\n}";

    expect_syntax(t, 3, 14, "expected ':'");
    ck_assert_int_eq(case_validate(t, strlen(t), NULL, &e), API_EINVALID);
    ck_assert_uint_eq(e.offset, (size_t)(strchr(t + 20, 'g') - t - 1));
    expect_syntax("{\"a\": [1, 2", 1, 12, "end of the text");
    expect_syntax("{\n \"a\": NaN}", 2, 7, "NaN");
    expect_syntax("{\"a\": 1,}", 1, 9, "trailing comma");
    expect_syntax("{\"a\": 01}", 1, 8, "leading zeros");
    expect_syntax("{} x", 1, 4, "after the JSON value");
    expect_syntax("  ", 1, 3, "empty");
    expect_syntax("{'a': 1}", 1, 2, "key in double quotes");
    /* columns count characters, not bytes: "é" is two bytes */
    expect_syntax("{\"\xc3\xa9\": tru}", 1, 7, "expected a value");
    expect_syntax("{\"a\": \"\xff\"}", 1, 8, "UTF-8");
}
END_TEST

/* Every text the strict check accepts, cJSON accepts (json_syntax.h). */
START_TEST(syntax_check_agrees_with_cjson)
{
    static const char *ok[] = {"{}",
                               "[]",
                               "0",
                               "-0.5e-3",
                               "\"\\ud83d\\ude00\"",
                               "[1e999]",
                               "\xEF\xBB\xBF{\"a\": null}",
                               "{\"a\": [true, false, {\"b\": \"\"}]}"};
    static const char *bad[] = {"\"\\ud800\"", "\"\\udc00x\"", "[1,]",
                                "{\"a\" 1}",   "\"\\x\"",      "[1 2]"};
    struct json_syntax_error se;
    char deep[2 * JSON_SYNTAX_MAX_DEPTH + 3];
    size_t k;
    int d;

    for (k = 0; k < sizeof(ok) / sizeof(ok[0]); k++) {
        cJSON *j = cJSON_ParseWithLength(ok[k], strlen(ok[k]));

        ck_assert_msg(json_syntax_check(ok[k], strlen(ok[k]), &se) == 0,
                      "%s rejected: %s", ok[k], se.reason);
        ck_assert_msg(j != NULL, "cJSON rejects %s", ok[k]);
        cJSON_Delete(j);
    }
    for (k = 0; k < sizeof(bad) / sizeof(bad[0]); k++)
        ck_assert_msg(json_syntax_check(bad[k], strlen(bad[k]), &se) != 0,
                      "%s accepted", bad[k]);
    /* the nesting limit is cJSON's: 1000 arrays pass, 1001 do not */
    for (d = 0; d <= JSON_SYNTAX_MAX_DEPTH; d++) {
        int n = d + 1;
        cJSON *j;

        if (d != JSON_SYNTAX_MAX_DEPTH - 1 && d != JSON_SYNTAX_MAX_DEPTH)
            continue;
        memset(deep, '[', (size_t)n);
        memset(deep + n, ']', (size_t)n);
        j = cJSON_ParseWithLength(deep, 2 * (size_t)n);
        ck_assert_int_eq(json_syntax_check(deep, 2 * (size_t)n, &se) == 0,
                         j != NULL);
        ck_assert_int_eq(j != NULL, n <= JSON_SYNTAX_MAX_DEPTH);
        cJSON_Delete(j);
    }
}
END_TEST

/* ---- field errors ---------------------------------------------------------
 */

static void expect_edit_error(const char *base, const char *pointer,
                              const char *value, const char *at,
                              const char *text)
{
    char *json = test_case_edit(base, pointer, value, NULL);

    test_expect_error(json, at, text);
    free(json);
}

START_TEST(wrong_types_are_named)
{
    const char *p = test_case_piston;

    expect_edit_error(p, "/machine/pistons", "\"9\"", "/machine/pistons",
                      "must be a number (got a string)");
    expect_edit_error(p, "/machine/pistons", "9.5", "/machine/pistons",
                      "must be an integer (got 9.5)");
    expect_edit_error(p, "/numerics", "{\"thermal\": 1}", "/numerics/thermal",
                      "must be true or false (got a number)");
    expect_edit_error(p, "/analysis", "3", "/analysis",
                      "must be one of \"gap\", \"cycle\" (got a number)");
    expect_edit_error(p, "/state/eccentricity_m", "3e-6",
                      "/state/eccentricity_m",
                      "must be an array of 4 numbers (got a number)");
    expect_edit_error(p, "/state/eccentricity_m/2", "\"x\"",
                      "/state/eccentricity_m/2", "must be a number");
    expect_edit_error(p, "/state/eccentricity_m", "[0, 0, 0]",
                      "/state/eccentricity_m", "must have 4 elements (got 3)");
    expect_edit_error(p, "/machine/piston", "[]", "/machine/piston",
                      "must be an object (got an array)");
    expect_edit_error(p, "/name", "\"\"", "/name", "1 to 128 characters");
    expect_edit_error(p, "/name", "\"a\\nb\"", "/name", "control characters");
}
END_TEST

START_TEST(unknown_keys_top_and_nested)
{
    const char *p = test_case_piston;
    char *json;

    expect_edit_error(p, "/colour", "1", "/colour", "unknown key");
    expect_edit_error(p, "/machine/piston/diamter_m", "0.02",
                      "/machine/piston/diamter_m",
                      "unknown key (did you mean \"diameter_m\"?)");
    expect_edit_error(p, "/numerics", "{\"grid\": {\"pistons\": [8, 2]}}",
                      "/numerics/grid/pistons", "did you mean \"piston\"");
    /* RFC 6901: ~ is written ~0 and / is written ~1 */
    json = test_case_edit(p, "/fluid", "{\"a/b~c\": 1}", NULL);
    test_expect_error(json, "/fluid/a~1b~0c", "unknown key");
    free(json);
    /* a key of another interface's state is unknown in this one */
    expect_edit_error(p, "/state/film_m", "[1e-5, 1e-5, 1e-5]", "/state/film_m",
                      "unknown key");
    test_expect_error("{\"analysis\": \"gap\", \"analysis\": \"gap\"}",
                      "/analysis", "more than once");
}
END_TEST

START_TEST(out_of_range_values)
{
    const char *p = test_case_piston;

    expect_edit_error(p, "/machine/piston/clearance_m", "-1e-5",
                      "/machine/piston/clearance_m",
                      "must be > 0 m (got -1e-05)");
    expect_edit_error(p, "/machine/piston/clearance_m", "0",
                      "/machine/piston/clearance_m", "must be > 0 m (got 0)");
    expect_edit_error(p, "/machine/piston/diameter_m", "0.5",
                      "/machine/piston/diameter_m",
                      "must be <= 0.2 m (got 0.5)");
    /* a value that only differs past 6 digits prints in full */
    expect_edit_error(p, "/machine/piston/clearance_m", "0.0010000001",
                      "/machine/piston/clearance_m",
                      "must be <= 0.001 m (got 0.0010000001");
    expect_edit_error(p, "/machine/pistons", "2", "/machine/pistons",
                      "must be >= 3 (got 2)");
    expect_edit_error(p, "/numerics", "{\"grid\": {\"piston\": [4, 32]}}",
                      "/numerics/grid/piston/0", "must be >= 8 cells (got 4)");
    expect_edit_error(p, "/numerics", "{\"grid\": {\"piston\": [1024, 512]}}",
                      "/numerics/grid/piston", "524288 cells: at most 262144");
    expect_edit_error(p, "/fluid", "{\"T0_C\": -300}", "/fluid/T0_C",
                      "must be > -273.15 degC");
}
END_TEST

/* text with the first occurrence of from replaced by to; malloc'd. */
static char *replace_once(const char *text, const char *from, const char *to)
{
    const char *at = strstr(text, from);
    size_t n = strlen(text) + strlen(to) + 1;
    char *out = malloc(n);

    ck_assert_ptr_nonnull(at);
    ck_assert_ptr_nonnull(out);
    snprintf(out, n, "%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
    return out;
}

START_TEST(huge_number_is_not_finite)
{
    /* JSON has no NaN or Infinity; 1e999 is how they sneak in (written as
     * text: cJSON would print an infinity back as null) */
    char *json = replace_once(test_case_piston, "\"clearance_m\": 1e-5",
                              "\"clearance_m\": 1e999");
    char *both;
    struct api_errors e;

    test_expect_error(json, "/machine/piston/clearance_m",
                      "must be a finite number");
    /* the eccentricity check against it stays silent: one error per
     * mistake */
    both = replace_once(json, "[3e-6,", "[-1e999,");
    ck_assert_int_eq(case_validate(both, strlen(both), NULL, &e), API_EINVALID);
    ck_assert_int_eq(e.n, 2);
    test_assert_error(&e, "/state/eccentricity_m/0", "must be a finite");
    free(both);
    free(json);
}
END_TEST

START_TEST(required_fields_and_parts)
{
    expect_edit_error(test_case_piston, "/state/p_chamber_Pa", TEST_DELETE,
                      "/state/p_chamber_Pa", "is required");
    expect_edit_error(test_case_piston, "/interface", TEST_DELETE, "/interface",
                      "required for a gap analysis");
    expect_edit_error(test_case_piston, "/machine/piston", TEST_DELETE,
                      "/machine/piston", "required for a piston gap");
    expect_edit_error(test_case_piston, "/state", TEST_DELETE, "/state",
                      "required for a gap analysis");
    expect_edit_error(test_case_block, "/machine/valve_plate", TEST_DELETE,
                      "/machine/valve_plate", "required for a block gap");
    expect_edit_error(test_case_piston, "/analysis", "\"cycle\"", "/state",
                      "only a gap analysis has a state");
    expect_edit_error(test_case_piston, "/analysis", "\"cycle\"",
                      "/machine/pitch_radius_m",
                      "required for a cycle analysis");
}
END_TEST

/* ---- cross-field checks -------------------------------------------------- */

START_TEST(inconsistent_values)
{
    expect_edit_error(test_case_slipper, "/machine/slipper/pocket_radius_m",
                      "0.013", "/machine/slipper/pocket_radius_m",
                      "smaller than outer_radius_m (0.013 m)");
    expect_edit_error(test_case_slipper, "/machine/slipper/orifice_diameter_m",
                      "0.02", "/machine/slipper/orifice_diameter_m",
                      "pocket's diameter");
    expect_edit_error(test_case_piston, "/state/eccentricity_m",
                      "[0, 0, 6e-6, 9e-6]", "/state/eccentricity_m",
                      "the piston would cut into the bore: |(e3, e4)| = "
                      "1.08167e-05 m");
    expect_edit_error(test_case_block, "/state/p_bore_Pa", "[1e5, 1e5]",
                      "/state/p_bore_Pa",
                      "one value per piston: 9 (machine/pistons), got 2");
    expect_edit_error(test_case_block, "/machine/pistons", "7",
                      "/state/p_bore_Pa", "9");
    expect_edit_error(test_case_block, "/machine/valve_plate/lp_port_deg",
                      "[160, 345]", "/machine/valve_plate/lp_port_deg",
                      "overlaps the high-pressure port");
    expect_edit_error(test_case_block, "/machine/valve_plate/hp_port_deg",
                      "[165, 15]", "/machine/valve_plate/hp_port_deg",
                      "start < end");
    expect_edit_error(test_case_block, "/machine/block/sealing_land_m/2",
                      "0.035", "/machine/block/sealing_land_m/2",
                      "greater than R2 = 0.035 m");
    expect_edit_error(test_case_block, "/machine/block/bearing_land_m",
                      "[0.047, 0.056]", "/machine/block/bearing_land_m/0",
                      "outside the outer sealing land");
    expect_edit_error(test_case_block, "/machine/valve_plate/kidney_angle_deg",
                      "40", "/machine/valve_plate/kidney_angle_deg",
                      "kidneys would overlap");
    /* tilted so far that the face reaches the plate inside its rim */
    expect_edit_error(test_case_slipper, "/state/film_m", "[1e-5, 1e-6, 1e-6]",
                      "/state/film_m", "the slipper and the swash plate");
    /* positive at R4, but not out at the bearing land's R6 */
    expect_edit_error(test_case_block, "/state/film_m",
                      "[8.4e-6, 2.4e-6, 2.4e-6]", "/state/film_m",
                      "radius 0.056 m");
    expect_edit_error(test_case_block, "/numerics",
                      "{\"grid\": {\"block\": [96, 8]}}",
                      "/numerics/grid/block/1", "at least 9");
    expect_edit_error(test_case_block, "/numerics",
                      "{\"grid\": {\"block\": [12, 16]}}",
                      "/numerics/grid/block/0", "must span a cell");
}
END_TEST

START_TEST(unusual_is_valid)
{
    /* a 100 mm piston with a 150 um clearance in a fluid of constant
     * viscosity; a block without bearing land; no name */
    char *json = test_case_edit(
        test_case_piston, "/machine/piston/diameter_m", "0.1",
        "/machine/piston/clearance_m", "150e-6", "/fluid",
        "{\"alpha_p_1_Pa\": 0, \"k_T_1_K\": 0}", "/state/eccentricity_m",
        "[100e-6, 0, 0, -100e-6]", NULL);
    char *c = test_expect_valid(json);

    free(c);
    free(json);
    json =
        test_case_edit(test_case_block, "/machine/block/bearing_land_m", "null",
                       "/numerics", "{\"grid\": {\"block\": [96, 6]}}", NULL);
    c = test_expect_valid(json);
    ck_assert_ptr_nonnull(strstr(c, "\"bearing_land_m\":null"));
    free(c);
    free(json);
}
END_TEST

/* ---- canonical form ------------------------------------------------------ */

static const cJSON *at(const cJSON *root, const char *a, const char *b,
                       const char *c)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(root, a);

    if (b)
        v = cJSON_GetObjectItemCaseSensitive(v, b);
    if (c)
        v = cJSON_GetObjectItemCaseSensitive(v, c);
    ck_assert_msg(v != NULL, "no %s/%s/%s in the canonical case", a, b ? b : "",
                  c ? c : "");
    return v;
}

START_TEST(canonical_fills_defaults_in_spec_order)
{
    char *json =
        test_case_edit(test_case_piston, "/fluid", "{\"T0_C\": 40}", NULL);
    char *c = test_expect_valid(json);
    cJSON *root = cJSON_Parse(c);
    const cJSON *k, *g;
    static const char *order[] = {"name",  "analysis", "interface", "machine",
                                  "fluid", "state",    "numerics"};
    int n = 0;

    ck_assert_ptr_nonnull(root);
    cJSON_ArrayForEach(k, root)
    {
        ck_assert_int_lt(n, 7);
        ck_assert_str_eq(k->string, order[n]);
        n++;
    }
    ck_assert_int_eq(n, 7);
    ck_assert_str_eq(at(root, "name", NULL, NULL)->valuestring, "unnamed");
    ck_assert_int_eq(at(root, "machine", "pistons", NULL)->valueint, 9);
    ck_assert_double_eq(at(root, "fluid", "viscosity_Pa_s", NULL)->valuedouble,
                        0.0167);
    /* defaults that follow other fields: the fluid's T0_C */
    ck_assert_double_eq(at(root, "state", "T_case_C", NULL)->valuedouble, 40);
    ck_assert_double_eq(
        at(root, "numerics", "wall_temperature_C", NULL)->valuedouble, 40);
    ck_assert_str_eq(at(root, "numerics", "cavitation", NULL)->valuestring,
                     "guembel");
    g = at(root, "numerics", "grid", "slipper");
    ck_assert_int_eq(cJSON_GetArraySize(g), 2);
    ck_assert_int_eq(cJSON_GetArrayItem(g, 0)->valueint,
                     SLIPPER_GAP_DEFAULT_NI);
    ck_assert_int_eq(cJSON_GetArrayItem(g, 1)->valueint,
                     SLIPPER_GAP_DEFAULT_NJ);
    /* optional fields without a default stay out */
    ck_assert_ptr_null(strstr(c, "pitch_radius_m"));
    ck_assert_ptr_null(strstr(c, "\"length_m\""));
    cJSON_Delete(root);
    free(c);
    free(json);
}
END_TEST

START_TEST(canonical_is_idempotent)
{
    const char *cases[] = {test_case_piston, test_case_slipper,
                           test_case_block};
    size_t k;

    for (k = 0; k < 3; k++) {
        char *c1 = test_expect_valid(cases[k]);
        char *c2 = test_expect_valid(c1);

        ck_assert_str_eq(c1, c2);
        ck_assert_str_ne(c1, cases[k]);
        free(c1);
        free(c2);
    }
}
END_TEST

START_TEST(block_bore_temperatures_follow_ports)
{
    char *json = test_case_edit(test_case_block, "/state/T_high_C", "80",
                                "/state/T_low_C", "40", NULL);
    char *c = test_expect_valid(json);

    /* bores at 0, 40, ..., 320 deg: 40..160 over the HP port [15, 165] */
    ck_assert_ptr_nonnull(
        strstr(c, "\"T_bore_C\":[40,80,80,80,80,40,40,40,40]"));
    free(c);
    free(json);
}
END_TEST

/* api/examples/<name>.json, malloc'd. */
static char *read_example(const char *name)
{
    char path[4096], *text;

    ck_assert_int_eq(test_repo_path(path, sizeof(path), "api/examples/"), 0);
    strncat(path, name, sizeof(path) - strlen(path) - 1);
    strncat(path, ".json", sizeof(path) - strlen(path) - 1);
    text = test_read_file(path, NULL);
    ck_assert_msg(text != NULL, "cannot read %s", path);
    return text;
}

START_TEST(examples_are_valid)
{
    static const char *names[] = {"gap-piston", "gap-slipper", "gap-block",
                                  "reference-75cc"};
    size_t k;

    for (k = 0; k < sizeof(names) / sizeof(names[0]); k++) {
        char *text = read_example(names[k]);
        char *c = test_expect_valid(text), *c2 = test_expect_valid(c);

        ck_assert_str_eq(c, c2);
        free(c2);
        free(c);
        free(text);
    }
}
END_TEST

/* ---- a cycle case -------------------------------------------------------- */

/* Only what a cycle has no default for: the reference pump of
 * docs/validation.md. */
static const char cycle_case[] =
    "{\"analysis\": \"cycle\", \"machine\": {\"pitch_radius_m\": 0.03935,"
    " \"swash_angle_deg\": 17,"
    " \"piston\": {\"diameter_m\": 0.021, \"clearance_m\": 1e-5,"
    " \"bushing_length_m\": 0.04, \"length_m\": 0.065, \"mass_kg\": 0.1},"
    " \"slipper\": {\"pocket_radius_m\": 0.009, \"outer_radius_m\": 0.013,"
    " \"orifice_diameter_m\": 1e-3, \"orifice_length_m\": 0.08,"
    " \"mass_kg\": 0.035, \"hold_down_N\": 75, \"ball_height_m\": 0.008},"
    " \"block\": {\"sealing_land_m\": [0.0315, 0.035, 0.044, 0.0475],"
    " \"bearing_land_m\": [0.05, 0.056], \"spring_force_N\": 1500},"
    " \"valve_plate\": {\"kidney_angle_deg\": 26, \"hp_port_deg\": [15, 165],"
    " \"lp_port_deg\": [195, 345], \"dead_volume_m3\": 3e-6,"
    " \"hp_volume_m3\": 1e-4}, \"contact\": {}},"
    " \"operating\": {\"speed_rpm\": 3000, \"p_high_Pa\": 220e5,"
    " \"p_low_Pa\": 20e5}, \"numerics\": {}}";

/* One edit of the cycle case and the error it must give at the same
 * pointer. */
struct bad_value {
    const char *pointer, *value, *text;
};

START_TEST(cycle_field_ranges)
{
    /* every field a cycle adds, just outside its range */
    static const struct bad_value bad[] = {
        {"/machine/piston/com_from_ball_m", "-0.001", "must be >= 0 m"},
        {"/machine/slipper/hold_down_N", "-1", "must be >= 0 N"},
        {"/machine/slipper/hold_down_N", "2e6", "must be <= 1e+06 N"},
        {"/machine/slipper/ball_height_m", "0", "must be > 0 m"},
        {"/machine/valve_plate/hp_volume_m3", "0", "must be > 0 m3"},
        {"/machine/valve_plate/hp_volume_m3", "2", "must be <= 1 m3"},
        {"/machine/valve_plate/groove_angle_deg", "90", "must be < 90 deg"},
        {"/machine/valve_plate/groove_angle_deg", "-1", "must be >= 0 deg"},
        {"/machine/valve_plate/groove_area_m2", "-1e-6", "must be >= 0 m2"},
        {"/machine/valve_plate/discharge_coefficient", "0", "must be > 0"},
        {"/machine/valve_plate/discharge_coefficient", "1.2", "must be <= 1"},
        {"/machine/contact/young_modulus_Pa", "0", "must be > 0 Pa"},
        {"/machine/contact/layer_m", "0", "must be > 0 m"},
        {"/operating/p_low_Pa", "0", "must be > 0 Pa"},
        {"/operating/p_high_Pa", "0", "must be > 0 Pa"},
        {"/operating/displacement_fraction", "0", "must be > 0"},
        {"/operating/T_high_C", "-300", "must be > -273.15 degC"},
        {"/operating/T_low_C", "1001", "must be <= 1000 degC"},
        {"/operating/T_case_C", "\"hot\"", "must be a number"},
        {"/operating/mode", "\"brake\"", "\"pump\", \"motor\""},
        {"/numerics/revolutions", "1", "must be >= 2"},
        {"/numerics/revolutions", "2.5", "must be an integer"},
        {"/numerics/max_revolutions", "1001", "must be <= 1000"},
        {"/numerics/step_deg", "0", "must be > 0 deg"},
        {"/numerics/step_deg", "12", "must be <= 10 deg"},
        {"/numerics/periodic_tolerance", "0", "must be > 0"},
        {"/numerics/parts", "\"half\"", "\"symmetric\", \"full\""},
        {"/numerics/fields_every_deg", "-10", "must be >= 0 deg"},
        {"/numerics/fields_every_deg", "361", "must be <= 360 deg"},
        {"/numerics/position_tolerance", "0", "must be > 0"},
        {"/numerics/newton_tolerance", "1", "must be <= 0.1"},
        {"/numerics/initial_slipper_film_m", "0", "must be > 0 m"},
        {"/numerics/initial_block_film_m", "2e-3", "must be <= 0.001 m"},
        {"/numerics/initial_eccentricity_m", "[0, 0, 0]",
         "must have 4 elements"},
    };
    size_t k;

    free(test_expect_valid(cycle_case));
    for (k = 0; k < sizeof(bad) / sizeof(bad[0]); k++)
        expect_edit_error(cycle_case, bad[k].pointer, bad[k].value,
                          bad[k].pointer, bad[k].text);
    /* an element of an array by its index */
    expect_edit_error(cycle_case, "/numerics/initial_eccentricity_m",
                      "[0, 0, 0, -2e-3]", "/numerics/initial_eccentricity_m/3",
                      "must be >= -0.001 m");
}
END_TEST

START_TEST(cycle_needs_its_fields)
{
    static const char *const required[] = {
        "/machine/piston/length_m",
        "/machine/piston/mass_kg",
        "/machine/slipper/mass_kg",
        "/machine/slipper/hold_down_N",
        "/machine/slipper/ball_height_m",
        "/machine/block/spring_force_N",
        "/machine/valve_plate/dead_volume_m3",
        "/machine/valve_plate/hp_volume_m3",
        "/machine/swash_angle_deg",
        "/operating",
    };
    size_t k;

    for (k = 0; k < sizeof(required) / sizeof(required[0]); k++)
        expect_edit_error(cycle_case, required[k], TEST_DELETE, required[k],
                          "is required for a cycle analysis");
    expect_edit_error(cycle_case, "/interface", "\"piston\"", "/interface",
                      "only a gap analysis names an interface");
}
END_TEST

/* Each edit (pairs of pointer and value, NULL-terminated) of the cycle
 * case gives an error at `at` containing text. */
static void expect_cycle_error(const char *at, const char *text, ...)
{
    struct api_errors e;
    char *json = test_case_edit(cycle_case, NULL), *edited;
    const char *pointer;
    va_list ap;

    va_start(ap, text);
    while ((pointer = va_arg(ap, const char *)) != NULL) {
        edited = test_case_edit(json, pointer, va_arg(ap, const char *), NULL);
        free(json);
        json = edited;
    }
    va_end(ap);
    ck_assert_int_eq(case_validate(json, strlen(json), NULL, &e), API_EINVALID);
    test_assert_error(&e, at, text);
    free(json);
}

START_TEST(cycle_cross_field_checks)
{
    expect_cycle_error("/machine/swash_angle_deg",
                       "must be > 0 deg for a cycle",
                       "/machine/swash_angle_deg", "-17", NULL);
    /* 2 R_B sin(pi / 9) = 26.9 mm between neighbouring bores */
    expect_cycle_error("/machine/piston/diameter_m", "the bores would overlap",
                       "/machine/piston/diameter_m", "0.027", NULL);
    expect_cycle_error("/machine/slipper/outer_radius_m",
                       "their slippers would overlap",
                       "/machine/slipper/outer_radius_m", "0.0135", NULL);
    /* 40 mm bushing + 24.06 mm stroke */
    expect_cycle_error("/machine/piston/length_m",
                       "must exceed bushing_length_m plus the stroke",
                       "/machine/piston/length_m", "0.064", NULL);
    expect_cycle_error("/machine/piston/com_from_ball_m",
                       "must be below length_m (0.065 m)",
                       "/machine/piston/com_from_ball_m", "0.065", NULL);
    expect_cycle_error("/machine/pitch_radius_m",
                       "between the kidney radii R2 = 0.035 m",
                       "/machine/pitch_radius_m", "0.034", NULL);
    /* five bores: a 57 deg kidney is larger than a 21 mm piston */
    expect_cycle_error("/machine/valve_plate/kidney_angle_deg",
                       "not smaller than the piston's", "/machine/pistons", "5",
                       "/machine/valve_plate/kidney_angle_deg", "57", NULL);
    expect_cycle_error("/machine/valve_plate/hp_port_deg",
                       "at least as wide as a kidney",
                       "/machine/valve_plate/hp_port_deg", "[15, 35]", NULL);
    expect_cycle_error("/machine/valve_plate/lp_port_deg",
                       "at least as wide as a kidney",
                       "/machine/valve_plate/lp_port_deg", "[195, 220]", NULL);
    expect_cycle_error("/machine/valve_plate/groove_angle_deg",
                       "the narrower bridge between the ports",
                       "/machine/valve_plate/groove_angle_deg", "30",
                       "/machine/valve_plate/groove_area_m2", "1e-6", NULL);
    expect_cycle_error("/machine/valve_plate/groove_angle_deg",
                       "must be below 180 deg", "/machine/pistons", "3",
                       "/machine/valve_plate/kidney_angle_deg", "100",
                       "/machine/valve_plate/hp_port_deg", "[10, 170]",
                       "/machine/valve_plate/lp_port_deg", "[190, 350]",
                       "/machine/valve_plate/groove_angle_deg", "85",
                       "/machine/valve_plate/groove_area_m2", "1e-6", NULL);
    expect_cycle_error("/machine/valve_plate/groove_area_m2",
                       "need a cross-section",
                       "/machine/valve_plate/groove_angle_deg", "4", NULL);
    expect_cycle_error("/machine/valve_plate/groove_area_m2",
                       "must be 0 without grooves",
                       "/machine/valve_plate/groove_area_m2", "1e-6", NULL);
    expect_cycle_error("/machine/valve_plate/hp_port_deg",
                       "delivery stroke of a pump",
                       "/machine/valve_plate/hp_port_deg", "[195, 345]",
                       "/machine/valve_plate/lp_port_deg", "[15, 165]", NULL);
    expect_cycle_error("/machine/valve_plate/hp_port_deg",
                       "where the chambers grow in a motor", "/operating/mode",
                       "\"motor\"", NULL);
    expect_cycle_error("/operating/p_low_Pa", "must be at least p_case_Pa",
                       "/operating/p_low_Pa", "0.5e5", NULL);
    expect_cycle_error("/operating/p_low_Pa", "must be below p_high_Pa",
                       "/operating/p_low_Pa", "230e5", NULL);
    expect_cycle_error("/numerics/step_deg", "whole steps",
                       "/numerics/step_deg", "0.7", NULL);
    expect_cycle_error("/numerics/fields_every_deg", "multiple of step_deg",
                       "/numerics/fields_every_deg", "5.25", NULL);
    expect_cycle_error("/numerics/max_revolutions",
                       "at least revolutions + 2 (7)", "/numerics/revolutions",
                       "5", "/numerics/max_revolutions", "4", NULL);
    /* equal to revolutions, or one more: the speed-up revolutions do not
     * count, so the run could never settle (issue 9) */
    expect_cycle_error("/numerics/max_revolutions",
                       "at least revolutions + 2 (7)", "/numerics/revolutions",
                       "5", "/numerics/max_revolutions", "5", NULL);
    expect_cycle_error("/numerics/max_revolutions",
                       "at least revolutions + 2 (7)", "/numerics/revolutions",
                       "5", "/numerics/max_revolutions", "6", NULL);
    expect_cycle_error("/numerics/max_revolutions",
                       "at least revolutions + 1 (3)", "/numerics/revolutions",
                       "2", "/numerics/max_revolutions", "2", NULL);
    /* 1000 revolutions of 3600 steps with 19 bodies */
    expect_cycle_error("/numerics/max_revolutions", "body steps: at most",
                       "/numerics/max_revolutions", "1000",
                       "/numerics/step_deg", "0.1", "/numerics/parts",
                       "\"full\"", NULL);
    expect_cycle_error("/numerics/fields_every_deg", "field values",
                       "/numerics/fields_every_deg", "0.5", "/numerics/grid",
                       "{\"block\": [1024, 256]}", NULL);
    expect_cycle_error("/numerics/initial_block_film_m",
                       "must be above min_film_m",
                       "/numerics/initial_block_film_m", "1e-7", NULL);
    expect_cycle_error("/numerics/initial_slipper_film_m",
                       "must be above min_film_m", "/numerics/min_film_m",
                       "1e-5", NULL);
    expect_cycle_error("/numerics/initial_eccentricity_m",
                       "the piston would cut into the bore",
                       "/numerics/initial_eccentricity_m", "[0, 0, 8e-6, 8e-6]",
                       NULL);
    expect_cycle_error("/numerics/grid/block/1", "at least 9", "/numerics/grid",
                       "{\"block\": [96, 8]}", NULL);
}
END_TEST

START_TEST(cycle_unusual_is_valid)
{
    char *json, *c;

    /* a motor: the HP port over the stroke where the chambers grow */
    json =
        test_case_edit(cycle_case, "/operating/mode", "\"motor\"",
                       "/machine/valve_plate/hp_port_deg", "[195, 345]",
                       "/machine/valve_plate/lp_port_deg", "[15, 165]", NULL);
    free(test_expect_valid(json));
    free(json);
    /* no hold-down, no spring, a case at the low pressure, every piston
     * simulated, one step per 10 deg and no fields */
    json = test_case_edit(cycle_case, "/machine/slipper/hold_down_N", "0",
                          "/machine/block/spring_force_N", "0",
                          "/operating/p_case_Pa", "20e5", "/numerics",
                          "{\"parts\": \"full\", \"step_deg\": 10, "
                          "\"fields_every_deg\": 0}",
                          NULL);
    free(test_expect_valid(json));
    free(json);
    /* a gap case ignores the cycle's numerics and the operating point */
    json = test_case_edit(test_case_piston, "/numerics",
                          "{\"step_deg\": 0.7, \"revolutions\": 9, "
                          "\"max_revolutions\": 3}",
                          "/operating",
                          "{\"speed_rpm\": 3000, \"p_high_Pa\": 220e5, "
                          "\"p_low_Pa\": 0.5e5}",
                          NULL);
    c = test_expect_valid(json);
    free(c);
    free(json);
}
END_TEST

START_TEST(cycle_canonical_fills_defaults)
{
    char *json = test_case_edit(cycle_case, "/fluid", "{\"T0_C\": 45}", NULL);
    char *c = test_expect_valid(json), *c2 = test_expect_valid(c);
    cJSON *root = cJSON_Parse(c);
    const cJSON *n, *e;

    ck_assert_str_eq(c, c2);
    ck_assert_ptr_nonnull(root);
    /* defaults that follow other fields */
    ck_assert_double_eq(
        at(root, "machine", "piston", "com_from_ball_m")->valuedouble, 0.0325);
    ck_assert_double_eq(at(root, "operating", "T_high_C", NULL)->valuedouble,
                        45);
    ck_assert_double_eq(at(root, "operating", "T_low_C", NULL)->valuedouble,
                        45);
    ck_assert_double_eq(at(root, "operating", "T_case_C", NULL)->valuedouble,
                        45);
    /* the table's */
    ck_assert_double_eq(
        at(root, "machine", "valve_plate", "discharge_coefficient")
            ->valuedouble,
        0.7);
    ck_assert_double_eq(
        at(root, "machine", "valve_plate", "groove_angle_deg")->valuedouble, 0);
    ck_assert_double_eq(
        at(root, "machine", "contact", "young_modulus_Pa")->valuedouble,
        1.1e11);
    ck_assert_double_eq(at(root, "machine", "contact", "layer_m")->valuedouble,
                        1e-3);
    n = at(root, "numerics", NULL, NULL);
    ck_assert_int_eq(at(n, "revolutions", NULL, NULL)->valueint, 3);
    ck_assert_int_eq(at(n, "max_revolutions", NULL, NULL)->valueint, 12);
    ck_assert_double_eq(at(n, "step_deg", NULL, NULL)->valuedouble, 0.5);
    ck_assert_double_eq(at(n, "periodic_tolerance", NULL, NULL)->valuedouble,
                        0.01);
    ck_assert_str_eq(at(n, "parts", NULL, NULL)->valuestring, "symmetric");
    ck_assert_double_eq(at(n, "fields_every_deg", NULL, NULL)->valuedouble, 10);
    ck_assert_double_eq(at(n, "position_tolerance", NULL, NULL)->valuedouble,
                        0.01);
    ck_assert_double_eq(at(n, "newton_tolerance", NULL, NULL)->valuedouble,
                        1e-6);
    ck_assert_double_eq(
        at(n, "initial_slipper_film_m", NULL, NULL)->valuedouble, 10e-6);
    ck_assert_double_eq(at(n, "initial_block_film_m", NULL, NULL)->valuedouble,
                        2e-6);
    e = at(n, "initial_eccentricity_m", NULL, NULL);
    ck_assert_int_eq(cJSON_GetArraySize(e), 4);
    ck_assert_double_eq(cJSON_GetArrayItem(e, 3)->valuedouble, 0);
    /* a cycle has neither interface nor state */
    ck_assert_ptr_null(cJSON_GetObjectItemCaseSensitive(root, "interface"));
    ck_assert_ptr_null(cJSON_GetObjectItemCaseSensitive(root, "state"));
    cJSON_Delete(root);
    free(c2);
    free(c);
    free(json);
}
END_TEST

/* ---- the list of errors -------------------------------------------------- */

START_TEST(errors_in_document_order)
{
    const char *t = "{\"state\": {\"p_chamber_Pa\": -1, \"eccentricity_m\":"
                    " [0, 0, 0, 0]}, \"analysis\": \"gap\", \"interface\":"
                    " \"piston\", \"machine\": {\"piston\": {\"diameter_m\":"
                    " 0.021, \"clearance_m\": 1e-5, \"bushing_length_m\": 7}},"
                    " \"zzz\": 1}";
    struct api_errors e;

    ck_assert_int_eq(case_validate(t, strlen(t), NULL, &e), API_EINVALID);
    ck_assert_int_eq(e.n, 3);
    ck_assert_str_eq(e.e[0].pointer, "/state/p_chamber_Pa");
    ck_assert_str_eq(e.e[1].pointer, "/machine/piston/bushing_length_m");
    ck_assert_str_eq(e.e[2].pointer, "/zzz");
}
END_TEST

START_TEST(errors_are_capped)
{
    char text[4096] = "{";
    struct api_errors e;
    size_t used = 1;
    int k;

    for (k = 0; k < 40; k++)
        used += (size_t)snprintf(text + used, sizeof(text) - used,
                                 "\"k%d\": 1, ", k);
    snprintf(text + used, sizeof(text) - used, "%s", test_case_piston + 1);
    ck_assert_int_eq(case_validate(text, strlen(text), NULL, &e), API_EINVALID);
    ck_assert_int_eq(e.n, API_MAX_FIELD_ERRORS);
    ck_assert_int_eq(e.truncated, 1);
    ck_assert_str_eq(e.e[0].pointer, "/k0");
    ck_assert_str_eq(e.e[API_MAX_FIELD_ERRORS - 1].pointer, "/k31");
}
END_TEST

START_TEST(not_an_object)
{
    test_expect_error("[1, 2]", "", "a case must be a JSON object");
}
END_TEST

/* ---- out of memory ------------------------------------------------------- */

/* Validates text failing each allocation in turn: every failure is
 * API_ENOMEM without a leak, until the run that needs no more. */
static void out_of_memory_in(const char *text)
{
    long fail_at, failures = 0, total = -1;
    struct api_errors e;

    for (fail_at = 1; fail_at < 100000; fail_at++) {
        char *canonical = (char *)1;
        int rc;

        test_oom_install(fail_at);
        rc = case_validate(text, strlen(text), &canonical, &e);
        if (rc == API_OK) {
            ck_assert_ptr_nonnull(canonical);
            cJSON_free(canonical);
            ck_assert_int_eq(test_oom_live(), 0);
            total = test_oom_allocations();
            break;
        }
        ck_assert_msg(rc == API_ENOMEM, "allocation %ld failed: rc %d", fail_at,
                      rc);
        ck_assert_ptr_null(canonical);
        ck_assert_msg(test_oom_live() == 0,
                      "%ld blocks leaked after allocation %ld failed",
                      test_oom_live(), fail_at);
        failures++;
    }
    test_oom_reset();
    /* every allocation of the successful run was failed once */
    ck_assert_int_gt(total, 10);
    ck_assert_int_eq(failures, total);
}

START_TEST(out_of_memory_at_every_allocation)
{
    out_of_memory_in(test_case_block);
    out_of_memory_in(cycle_case);
}
END_TEST

Suite *case_suite(void)
{
    Suite *s = suite_create("case");
    TCase *tc = tcase_create("format");
    TCase *oom = tcase_create("out_of_memory");

    tcase_add_test(tc, malformed_json_reports_position);
    tcase_add_test(tc, syntax_check_agrees_with_cjson);
    tcase_add_test(tc, wrong_types_are_named);
    tcase_add_test(tc, unknown_keys_top_and_nested);
    tcase_add_test(tc, out_of_range_values);
    tcase_add_test(tc, huge_number_is_not_finite);
    tcase_add_test(tc, required_fields_and_parts);
    tcase_add_test(tc, inconsistent_values);
    tcase_add_test(tc, unusual_is_valid);
    tcase_add_test(tc, canonical_fills_defaults_in_spec_order);
    tcase_add_test(tc, canonical_is_idempotent);
    tcase_add_test(tc, block_bore_temperatures_follow_ports);
    tcase_add_test(tc, examples_are_valid);
    tcase_add_test(tc, errors_in_document_order);
    tcase_add_test(tc, errors_are_capped);
    tcase_add_test(tc, not_an_object);
    tcase_add_test(tc, cycle_field_ranges);
    tcase_add_test(tc, cycle_needs_its_fields);
    tcase_add_test(tc, cycle_cross_field_checks);
    tcase_add_test(tc, cycle_unusual_is_valid);
    tcase_add_test(tc, cycle_canonical_fills_defaults);
    suite_add_tcase(s, tc);
    tcase_add_checked_fixture(oom, NULL, test_oom_reset);
    tcase_add_test(oom, out_of_memory_at_every_allocation);
    tcase_set_timeout(oom, 60);
    suite_add_tcase(s, oom);
    return s;
}
