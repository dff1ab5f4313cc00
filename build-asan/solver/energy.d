build-asan/solver/energy.o: solver/energy.c solver/energy.h solver/film.h \
 solver/fluid.h solver/grid.h solver/errors.h solver/sparse.h
solver/energy.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/errors.h:
solver/sparse.h:
