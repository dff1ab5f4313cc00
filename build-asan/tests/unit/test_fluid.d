build-asan/tests/unit/test_fluid.o: tests/unit/test_fluid.c \
 solver/fluid.h tests/unit/suites.h
solver/fluid.h:
tests/unit/suites.h:
