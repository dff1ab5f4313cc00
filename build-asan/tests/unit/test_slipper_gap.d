build-asan/tests/unit/test_slipper_gap.o: tests/unit/test_slipper_gap.c \
 solver/errors.h solver/slipper_gap.h solver/gap.h solver/film.h \
 solver/fluid.h solver/grid.h tests/unit/suites.h tests/unit/testutil.h \
 solver/fluid.h
solver/errors.h:
solver/slipper_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
tests/unit/suites.h:
tests/unit/testutil.h:
solver/fluid.h:
