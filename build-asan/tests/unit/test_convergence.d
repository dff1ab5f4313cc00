build-asan/tests/unit/test_convergence.o: tests/unit/test_convergence.c \
 tests/unit/suites.h tests/unit/testutil.h solver/fluid.h \
 tests/bench/reference_states.h solver/block_gap.h solver/gap.h \
 solver/film.h solver/fluid.h solver/grid.h solver/piston_gap.h \
 solver/slipper_gap.h
tests/unit/suites.h:
tests/unit/testutil.h:
solver/fluid.h:
tests/bench/reference_states.h:
solver/block_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/piston_gap.h:
solver/slipper_gap.h:
