build-asan/tests/unit/test_grid.o: tests/unit/test_grid.c solver/errors.h \
 solver/grid.h tests/unit/suites.h
solver/errors.h:
solver/grid.h:
tests/unit/suites.h:
