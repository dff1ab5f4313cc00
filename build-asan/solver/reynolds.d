build-asan/solver/reynolds.o: solver/reynolds.c solver/errors.h \
 solver/reynolds.h solver/film.h solver/fluid.h solver/grid.h \
 solver/sparse.h
solver/errors.h:
solver/reynolds.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/sparse.h:
