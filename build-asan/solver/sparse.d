build-asan/solver/sparse.o: solver/sparse.c solver/errors.h \
 solver/sparse.h solver/grid.h
solver/errors.h:
solver/sparse.h:
solver/grid.h:
