build-asan/tests/unit/test_reynolds.o: tests/unit/test_reynolds.c \
 solver/errors.h solver/film.h solver/fluid.h solver/grid.h \
 tests/unit/suites.h
solver/errors.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
tests/unit/suites.h:
