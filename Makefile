# swashgap: one non-recursive Makefile with explicit object lists.
#
#   make            build build/swashgap and the test programs
#   make deps       install the Debian packages the build needs (as root)
#   make test       deps + build + every test (unit, integration, browser,
#                   the validating proxy)
#   make browser    the browser tests alone (Chromium on the real daemon)
#   make bench      benchmarks (not tests: they print figures, never fail
#                   on speed)
#   make bench-cycle  the cycle against the commit before issue 10 alone
#   make bench-cost the cost estimate against measured solve times
#   make sensitivity  the reference pump over its estimated parameters
#   make asan       build and run the unit tests with ASan + UBSan
#   make fuzz       the libFuzzer targets of tests/fuzz/ (clang, ASan +
#                   UBSan), FUZZ_SECONDS each (60); make test runs each
#                   for FUZZ_TEST_SECONDS (5)
#   make openapi    regenerate api/openapi.json's schemas from the tables
#   make lint-openapi  Redocly's linter on api/openapi.json
#   make check-openapi-proxy  real traffic through Stoplight Prism's
#                   validating proxy in front of the daemon (make test runs it)
#   make check-api-fuzz  requests generated from the OpenAPI document to
#                   every operation, through the proxy, for
#                   FUZZ_API_TEST_SECONDS (20; make test runs it, seed 1)
#   make fuzz-api   the same for FUZZ_API_SECONDS (600) with a new seed
#                   (FUZZ_API_SEED=N to replay), going on past failures
#   make check-style  clang-format and the banned-function list
#   make run        deps + build + start the service on 127.0.0.1:8080
#                   (PORT=N and DB=FILE choose another port and database)
#   make clean
# V=1 shows the commands; WERROR=1 turns warnings into errors (CI sets it).

B ?= build
CC ?= cc
OPT ?= -O2
WARN = -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
       -Wpointer-arith -Wformat=2
ifeq ($(WERROR),1)
WARN += -Werror
endif
SAN ?=
PKG_CONFIG ?= pkg-config
PKGS_SERVER = libcjson libmicrohttpd sqlite3 libcurl libsodium

CPPFLAGS += -D_DEFAULT_SOURCE -I. -I/usr/include/suitesparse
CFLAGS += -std=c11 $(OPT) -g $(WARN) $(SAN) -MMD -MP
LDFLAGS += $(SAN)
SOLVER_LIBS = -lsundials_arkode -lsundials_cvode -lsundials_nvecserial \
	-lsundials_sunlinsolklu -lsundials_sunlinsolspgmr -lsundials_sunmatrixsparse \
	-lsundials_sunlinsoldense -lsundials_sunmatrixdense -lklu -lamd \
	-lcolamd -lbtf -lsuitesparseconfig -lm
pc_cflags = $(shell $(PKG_CONFIG) --cflags $(1) 2>/dev/null)
pc_libs = $(shell $(PKG_CONFIG) --libs $(1) 2>/dev/null)

ifeq ($(V),1)
Q =
else
Q = @
endif

# ---- sources --------------------------------------------------------------

SOLVER_SRC = solver/errors.c solver/fluid.c solver/grid.c solver/dense.c solver/sparse.c \
	solver/reynolds.c solver/reynolds_response.c solver/energy.c solver/anderson.c solver/film.c solver/gap.c \
	solver/piston_gap.c solver/slipper_gap.c solver/block_gap.c \
	solver/body.c solver/motion.c solver/kinematics.c solver/valve_plate.c \
	solver/chamber.c solver/cycle.c solver/cycle_loads.c \
	solver/cycle_record.c solver/cycle_settle.c solver/cycle_guess.c solver/cycle_positions.c \
	solver/halfspace.c \
	solver/deflection.c solver/deflection_couple.c solver/deflection_file.c solver/gap_elastic.c solver/gap_elastic_newton.c solver/krylov_vectors.c \
	solver/gap_contact.c
API_SRC = api/json_syntax.c api/spec.c api/case_model.c api/case_check.c \
	api/case.c api/case_cost.c api/case_model_cycle.c api/run_summary.c \
	api/run.c api/run_cycle.c
API_SRC += api/problem.c api/json_util.c api/job_json.c api/design_json.c \
	api/worker_json.c api/result_json.c api/base64.c api/floats.c \
	api/openapi_gen.c
API_SRC += api/study_json.c api/json_pointer.c api/design_diff.c \
	api/case_matrix.c
# Everything of server/ but main.c goes into an archive, so that the test
# runner links only the modules its tests use.
SERVER_SRC = server/cmd_solve.c server/cmd_matrix.c server/cli_file.c
SERVER_SRC += server/clock.c server/log.c server/buf.c server/digest.c \
	server/store.c server/store_jobs.c server/store_designs.c \
	server/store_tokens.c server/store_matrices.c server/embed.c \
	server/auth.c server/waitlist.c \
	server/metrics.c server/queue.c server/http.c server/routes_jobs.c \
	server/routes_designs.c server/routes_worker.c server/routes_meta.c \
	server/routes_web.c server/routes_studies.c server/store_studies.c \
	server/routes_design_views.c server/routes_matrices.c \
	server/conns.c server/sse.c server/client.c server/worker.c server/executor.c \
	server/args.c server/cmd_serve.c server/cmd_worker.c server/cmd_token.c \
	server/http_params.c server/http_path.c server/listen.c
# The Slurm executor (docs/slurm.md) and what it needs.
SERVER_SRC += server/subproc.c server/executor_slurm.c server/args_file.c
SERVER_MAIN = server/main.c
UNIT_SRC = tests/unit/main.c tests/unit/test_fluid.c tests/unit/test_grid.c \
	tests/unit/test_reynolds.c tests/unit/test_piston_gap.c \
	tests/unit/test_slipper_gap.c tests/unit/test_block_gap.c \
	tests/unit/test_cavitation.c tests/unit/test_thermal.c \
	tests/unit/test_convergence.c tests/unit/test_motion.c \
	tests/unit/test_kinematics.c tests/unit/test_valve_plate.c \
	tests/unit/test_chamber.c tests/unit/test_cycle.c \
	tests/unit/test_cycle_loads.c tests/unit/test_deflection.c tests/unit/test_deflection_couple.c \
	tests/unit/test_sparse.c \
	tests/unit/test_gap_elastic.c tests/unit/test_gap_contact.c \
	tests/unit/test_krylov_vectors.c
UNIT_SRC += tests/unit/testcase.c tests/unit/test_case.c tests/unit/test_run.c \
	tests/unit/test_case_matrix.c \
	tests/unit/test_cli.c tests/unit/test_cycle_case.c
UNIT_SRC += tests/unit/tmpdir.c tests/unit/test_store.c \
	tests/unit/test_service_json.c tests/unit/test_auth.c \
	tests/unit/test_subproc.c tests/unit/test_input.c \
	tests/unit/test_openapi.c
# Integration tests: the real daemon on a loopback port, in the same runner.
UNIT_SRC += tests/integration/harness.c tests/integration/openapi_check.c \
	tests/integration/test_api.c tests/integration/test_faults.c \
	tests/integration/test_web.c tests/integration/test_slurm.c \
	tests/integration/test_http.c tests/integration/test_admission.c \
	tests/integration/test_floods.c tests/integration/test_studies.c tests/integration/test_hostile.c \
	tests/integration/test_matrices.c tests/integration/block_matrix.c \
	tests/integration/test_slipper_matrix.c tests/integration/slipper_matrix.c \
	tests/integration/test_full_disk.c
# The fuzz targets (tools/fuzz.sh) and the dictionary they share.
FUZZ_TARGETS = case submission design worker
FUZZ_SRC = $(FUZZ_TARGETS:%=tests/fuzz/fuzz_%.c) tests/fuzz/fuzz.c \
	tests/fuzz/dict.c
# The generator of api/openapi.json's schemas (make openapi).
TOOL_SRC = tools/openapi.c
BENCH_SRC = tests/bench/bench_solver.c tests/bench/grid_study.c \
	tests/bench/bench_cycle.c tests/bench/bare_httpd.c \
	tests/bench/bench_deflection.c tests/bench/bench_cost.c \
	tests/bench/bench_elastic.c
# The results page (docs/web.md): its own files, the plotting libraries'
# dist files (copied from node_modules, which npm ci fills as
# package-lock.json pins), and the example cases its form starts from.
WEB_FILES = web/index.html web/app.css web/main.js web/api.js \
	web/events.js web/units.js web/inspect.js web/jobs_view.js \
	web/submit_view.js web/case_form.js web/job_view.js web/summary.js \
	web/series_plots.js web/fields_view.js web/heatmap.js \
	web/compare_view.js web/downloads.js web/studies_view.js \
	web/study_view.js web/designs_view.js web/trust.js web/partial_view.js \
	web/case_diff.js
VENDOR_FILES = web/vendor/uPlot.esm.js web/vendor/uPlot.min.css \
	web/vendor/d3-color.min.js web/vendor/d3-interpolate.min.js \
	web/vendor/d3-scale-chromatic.min.js web/vendor/d3-array.min.js \
	web/vendor/d3-contour.min.js
EXAMPLES = api/examples/reference-75cc.json api/examples/gap-piston.json \
	api/examples/gap-slipper.json api/examples/gap-block.json
BROWSER_TESTS = tests/browser/modules.test.mjs tests/browser/auth.test.mjs \
	tests/browser/page.test.mjs tests/browser/studies.test.mjs \
	tests/browser/matrix.test.mjs tests/browser/deformation.test.mjs
# Files built into the binary (tools/embed.sh): migrations, OpenAPI, the
# page.
MIGRATIONS = migrations/0001_init.sql migrations/0002_admission.sql \
	migrations/0003_studies.sql migrations/0004_influence_matrices.sql
EMBED_FILES = $(MIGRATIONS) api/openapi.json $(WEB_FILES) $(VENDOR_FILES) \
	$(EXAMPLES)

SOLVER_OBJ = $(SOLVER_SRC:%.c=$(B)/%.o)
API_OBJ = $(API_SRC:%.c=$(B)/%.o)
SERVER_OBJ = $(SERVER_SRC:%.c=$(B)/%.o) $(B)/gen/embed.o
SERVER_MAIN_OBJ = $(SERVER_MAIN:%.c=$(B)/%.o)
UNIT_OBJ = $(UNIT_SRC:%.c=$(B)/%.o)
BENCH_OBJ = $(BENCH_SRC:%.c=$(B)/%.o)
FUZZ_OBJ = $(FUZZ_SRC:%.c=$(B)/%.o)
TOOL_OBJ = $(TOOL_SRC:%.c=$(B)/%.o)
ALL_OBJ = $(SOLVER_OBJ) $(API_OBJ) $(SERVER_OBJ) $(SERVER_MAIN_OBJ) \
	$(UNIT_OBJ) $(BENCH_OBJ) $(FUZZ_OBJ) $(TOOL_OBJ)

# api/ and server/ objects see cJSON, libmicrohttpd, SQLite, curl, sodium.
$(API_OBJ) $(SERVER_OBJ) $(SERVER_MAIN_OBJ) $(UNIT_OBJ) $(BENCH_OBJ) \
		$(FUZZ_OBJ) $(TOOL_OBJ): CPPFLAGS += $(call pc_cflags,$(PKGS_SERVER) check)
SERVER_LIBS = $(call pc_libs,$(PKGS_SERVER)) -lpthread

# ---- targets --------------------------------------------------------------

.PHONY: all deps test test-loaded unit browser bench bench-cost bench-cycle bench-elastic grid-study sensitivity \
	asan fuzz fuzz-build openapi lint-openapi check-openapi-proxy \
	check-api-fuzz fuzz-api check-style \
	run clean
all: $(B)/test_unit $(B)/swashgap $(B)/bench_solver $(B)/grid_study \
	$(B)/bench_cycle $(B)/bare_httpd $(B)/bench_deflection $(B)/bench_cost \
	$(B)/bench_elastic $(B)/openapi

deps:
	$(Q)sh tools/deps.sh

$(B)/libswashgap.a: $(SOLVER_OBJ)
	@echo "  AR      $@"
	$(Q)rm -f $@ && ar rcs $@ $^

$(B)/libswashgap_server.a: $(SERVER_OBJ)
	@echo "  AR      $@"
	$(Q)rm -f $@ && ar rcs $@ $^

$(B)/libswashgap_api.a: $(API_OBJ)
	@echo "  AR      $@"
	$(Q)rm -f $@ && ar rcs $@ $^

$(B)/swashgap: $(SERVER_MAIN_OBJ) $(B)/libswashgap_server.a \
		$(B)/libswashgap_api.a $(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $(SERVER_MAIN_OBJ) \
		$(B)/libswashgap_server.a $(B)/libswashgap_api.a \
		$(B)/libswashgap.a $(SERVER_LIBS) $(SOLVER_LIBS)

$(B)/test_unit: $(UNIT_OBJ) $(B)/libswashgap_server.a $(B)/libswashgap_api.a \
		$(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $(UNIT_OBJ) $(B)/libswashgap_server.a \
		$(B)/libswashgap_api.a $(B)/libswashgap.a \
		$(call pc_libs,check) $(SERVER_LIBS) $(SOLVER_LIBS)

# npm ci runs only when the lock (or package.json) is newer than the last
# install, so a build with node_modules in place needs no network. One
# recipe for each package's stamp: its first prerequisite is the
# package.json whose directory it installs.
define npm_ci
	@echo "  NPM     ci ($(patsubst %/,%,$(dir $<)))"
	$(Q)cd $(dir $<) && npm ci --no-audit --no-fund --loglevel=error
	$(Q)touch $@
endef
NPM_STAMP = node_modules/.swashgap-installed
$(NPM_STAMP): package.json package-lock.json
	$(npm_ci)

# The libraries' files, as each package ships them in its dist/.
web/vendor/%: $(NPM_STAMP)
	@mkdir -p $(@D)
	$(Q)cp node_modules/$(VENDOR_PKG_$*)/dist/$* $@
VENDOR_PKG_uPlot.esm.js = uplot
VENDOR_PKG_uPlot.min.css = uplot
VENDOR_PKG_d3-color.min.js = d3-color
VENDOR_PKG_d3-interpolate.min.js = d3-interpolate
VENDOR_PKG_d3-scale-chromatic.min.js = d3-scale-chromatic
VENDOR_PKG_d3-array.min.js = d3-array
VENDOR_PKG_d3-contour.min.js = d3-contour

$(B)/gen/embed.c: tools/embed.sh $(EMBED_FILES)
	@mkdir -p $(@D)
	@echo "  EMBED   $@"
	$(Q)sh tools/embed.sh $@ $(EMBED_FILES)

$(B)/gen/embed.o: $(B)/gen/embed.c
	@echo "  CC      $<"
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) -Wno-missing-prototypes -c -o $@ $<

$(B)/bench_solver $(B)/grid_study $(B)/bench_deflection: $(B)/%: \
		$(B)/tests/bench/%.o \
		$(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $< $(B)/libswashgap.a $(SOLVER_LIBS)

# api/openapi.json's generated schemas, rewritten in place.
openapi: $(B)/openapi
	$(Q)$(B)/openapi api/openapi.json

# The document through a real OpenAPI linter (Redocly CLI, pinned in
# tools/openapi-lint/package-lock.json and installed there, not with the
# page's libraries): errors fail, warnings are printed.
LINT_STAMP = tools/openapi-lint/node_modules/.swashgap-installed
$(LINT_STAMP): tools/openapi-lint/package.json \
		tools/openapi-lint/package-lock.json
	$(npm_ci)
lint-openapi: $(LINT_STAMP)
	$(Q)tools/openapi-lint/node_modules/.bin/redocly lint --format=summary \
		api/openapi.json

# Real traffic through a validating proxy that we did not write: Stoplight
# Prism (pinned in tools/openapi-proxy/package-lock.json, installed there
# as the linter is) in front of the daemon; tests/proxy/ fails on every
# violation of the document it reports.
PROXY_STAMP = tools/openapi-proxy/node_modules/.swashgap-installed
$(PROXY_STAMP): tools/openapi-proxy/package.json \
		tools/openapi-proxy/package-lock.json
	$(npm_ci)
check-openapi-proxy: $(B)/swashgap $(PROXY_STAMP)
	$(Q)SWASHGAP_BUILD=$(B) node --test tests/proxy/openapi_proxy.test.mjs

# The API fuzz (tests/proxy/api_fuzz.test.mjs, docs/fuzzing.md): fast-check
# (installed with Prism) draws requests from the document's schemas and
# mutations of valid bodies. make test runs a short one with a fixed seed,
# which stops at the first failure; fuzz-api a long one with a new seed
# (printed), which reports one of each kind of failure at the end.
FUZZ_API_TEST_SECONDS = 20
FUZZ_API_SECONDS ?= 600
FUZZ_API_SEED ?= $(shell date +%s)
check-api-fuzz: $(B)/swashgap $(PROXY_STAMP)
	$(Q)SWASHGAP_BUILD=$(B) FUZZ_API_SEED=1 \
		FUZZ_API_SECONDS=$(FUZZ_API_TEST_SECONDS) \
		node --test tests/proxy/api_fuzz.test.mjs
fuzz-api: $(B)/swashgap $(PROXY_STAMP)
	$(Q)SWASHGAP_BUILD=$(B) FUZZ_API_SEED=$(FUZZ_API_SEED) \
		FUZZ_API_SECONDS=$(FUZZ_API_SECONDS) FUZZ_API_KEEP_GOING=1 \
		node --test tests/proxy/api_fuzz.test.mjs

$(B)/openapi: $(B)/tools/openapi.o $(API_OBJ) $(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $< $(API_OBJ) $(B)/libswashgap.a \
		$(call pc_libs,libcjson) $(SOLVER_LIBS)

$(B)/bench_cycle $(B)/bench_cost $(B)/bench_elastic: $(B)/%: $(B)/tests/bench/%.o $(API_OBJ) \
		$(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $< $(API_OBJ) $(B)/libswashgap.a \
		$(call pc_libs,libcjson) $(SOLVER_LIBS)

# The baseline of the service benchmark (tools/bench_service.sh).
$(B)/bare_httpd: $(B)/tests/bench/bare_httpd.o
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $< $(call pc_libs,libmicrohttpd sqlite3) \
		-lpthread

$(B)/%.o: %.c
	@mkdir -p $(@D)
	@echo "  CC      $<"
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

# The unit tests run in one Check runner, every test in its own process
# with a timeout; its summary line is the last line of the output. The
# browser tests (node's test runner driving Chromium on the real daemon),
# the validating proxy's (about 10 s) and the API fuzz (about 25 s) run
# before it.
test: deps
	$(Q)$(MAKE) --no-print-directory all
	$(Q)$(MAKE) --no-print-directory browser
	$(Q)$(MAKE) --no-print-directory check-openapi-proxy
	$(Q)$(MAKE) --no-print-directory check-api-fuzz
	$(Q)$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=$(FUZZ_TEST_SECONDS)
	$(Q)$(B)/test_unit

# Screenshots and the measured page-open times land in $(B)/browser/.
# One file at a time: the page-open time is measured with nothing else of
# the suite running beside it.
browser: $(B)/swashgap $(NPM_STAMP)
	$(Q)for t in $(BROWSER_TESTS); do \
		SWASHGAP_BUILD=$(B) node --test $$t || exit 1; done

unit: all
	$(Q)$(B)/test_unit

# make test with the machine loaded (tools/loaded.sh): LOAD_CPUS CPU hogs
# beside it, twice the cores by default. Not part of make test: it is the
# check that no test measures the machine's speed.
LOAD_CPUS ?= $(shell echo $$((2 * $$(nproc))))
test-loaded: deps
	$(Q)sh tools/loaded.sh $(LOAD_CPUS) $(MAKE) --no-print-directory test

# Benchmarks print figures; they are never pass/fail on speed. The Slurm
# one (docs/slurm.md) starts the one-node cluster of the tests.
bench: deps
	$(Q)$(MAKE) --no-print-directory all
	$(Q)$(B)/bench_solver
	$(Q)$(B)/bench_deflection
	$(Q)$(B)/bench_cycle
	$(Q)$(B)/bench_elastic
	$(Q)$(B)/bench_elastic tests/bench/gentle-elastic-steel.json
	$(Q)sh tools/bench_cycle.sh $(B)
	$(Q)sh tools/bench_service.sh $(B)
	$(Q)sh tools/bench_slurm.sh $(B)

bench-cycle: all
	$(Q)sh tools/bench_cycle.sh $(B)

# Elastic faces against rigid ones in a short cycle (issue 13), 3 rounds:
# faces ten times as stiff as steel (weakly coupled), then a steel block.
bench-elastic: all
	$(Q)$(B)/bench_elastic
	$(Q)$(B)/bench_elastic tests/bench/gentle-elastic-steel.json

# The calibration of the cost estimate (docs/case-format.md, "Cost"):
# measured against estimated solve times, about 20 minutes.
bench-cost: all
	$(Q)$(B)/bench_cost

# The grid-convergence study behind the default grids (about 2 minutes).
grid-study: all
	$(Q)$(B)/grid_study

# The reference pump at both ends of each estimated parameter's range
# (docs/validation.md): about 35 cycle runs, an hour on two cores.
sensitivity: deps
	$(Q)$(MAKE) --no-print-directory $(B)/swashgap
	$(Q)sh tools/sensitivity.sh $(B) 2

# float-cast-overflow is not in GCC's "undefined": a double out of an
# int's range (issue 9's (int)ceil(360 / 0)) must stop the run too.
asan:
	$(Q)$(MAKE) --no-print-directory B=build-asan OPT=-O1 \
		SAN="-fsanitize=address,undefined,float-cast-overflow \
		-fno-omit-frame-pointer" all
	$(Q)ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 \
		CK_FORK=no build-asan/test_unit

# libFuzzer needs clang; the targets and everything they call are built
# with coverage, ASan and UBSan (no recovery: any finding stops the run)
# in build-fuzz/. tools/fuzz.sh runs them.
FUZZ_SECONDS ?= 60
FUZZ_TEST_SECONDS ?= 5
FUZZ_SAN = -fsanitize=address,undefined -fno-sanitize-recover=all \
	-fno-omit-frame-pointer
fuzz:
	$(Q)$(MAKE) --no-print-directory B=build-fuzz CC=clang OPT=-O1 \
		SAN="-fsanitize=fuzzer-no-link $(FUZZ_SAN)" fuzz-build
	$(Q)sh tools/fuzz.sh build-fuzz $(FUZZ_SECONDS) $(FUZZ_TARGETS)

fuzz-build: $(FUZZ_TARGETS:%=$(B)/fuzz_%) $(B)/fuzz-dict

$(B)/fuzz_%: $(B)/tests/fuzz/fuzz_%.o $(B)/tests/fuzz/fuzz.o \
		$(B)/libswashgap_api.a $(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -fsanitize=fuzzer -o $@ $^ \
		$(call pc_libs,libcjson) $(SOLVER_LIBS)

$(B)/fuzz-dict: $(B)/tests/fuzz/dict.o $(B)/libswashgap_api.a \
		$(B)/libswashgap.a
	@echo "  LINK    $@"
	$(Q)$(CC) $(LDFLAGS) -o $@ $^ $(call pc_libs,libcjson) $(SOLVER_LIBS)

STYLE_FILES = $(wildcard solver/*.[ch] api/*.[ch] server/*.[ch] \
	tests/*/*.[ch] tools/*.c)
# A banned call is the name followed by '(': the words themselves may stand
# in prose ("the film gets ..."); snprintf and fgets do not match \b.
BANNED = \b(sprintf|strcpy|strcat|strtok|atoi|gets)[[:space:]]*\(
# The page's and the node tests' JavaScript must at least parse.
JS_FILES = $(filter %.js,$(WEB_FILES)) $(wildcard tests/browser/*.mjs) \
	$(wildcard tests/proxy/*.mjs)
check-style:
	$(Q)clang-format --dry-run -Werror $(STYLE_FILES)
	$(Q)for f in $(JS_FILES); do node --check $$f || exit 1; done
	$(Q)! grep -nE '$(BANNED)' $(STYLE_FILES) \
		|| (echo "banned function used (see STYLE.md)"; exit 1)

# Builds what is missing (installing packages first) and starts the
# service on 127.0.0.1:$(PORT) with $(DB) and its local workers.
PORT ?= 8080
DB ?= ./swashgap.db
run: deps
	$(Q)$(MAKE) --no-print-directory $(B)/swashgap
	$(Q)PORT=$(PORT) DB=$(DB) sh tools/run.sh $(B)

clean:
	rm -rf build build-asan build-fuzz web/vendor

-include $(ALL_OBJ:.o=.d)
