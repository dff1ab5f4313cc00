build-asan/tests/unit/test_cavitation.o: tests/unit/test_cavitation.c \
 solver/errors.h solver/piston_gap.h solver/gap.h solver/film.h \
 solver/fluid.h solver/grid.h solver/slipper_gap.h tests/unit/suites.h \
 tests/unit/testutil.h solver/fluid.h
solver/errors.h:
solver/piston_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/slipper_gap.h:
tests/unit/suites.h:
tests/unit/testutil.h:
solver/fluid.h:
