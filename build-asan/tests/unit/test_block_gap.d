build-asan/tests/unit/test_block_gap.o: tests/unit/test_block_gap.c \
 solver/block_gap.h solver/gap.h solver/film.h solver/fluid.h \
 solver/grid.h solver/errors.h tests/unit/suites.h tests/unit/testutil.h \
 solver/fluid.h
solver/block_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/errors.h:
tests/unit/suites.h:
tests/unit/testutil.h:
solver/fluid.h:
