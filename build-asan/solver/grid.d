build-asan/solver/grid.o: solver/grid.c solver/errors.h solver/grid.h
solver/errors.h:
solver/grid.h:
