build-asan/solver/film.o: solver/film.c solver/anderson.h solver/energy.h \
 solver/film.h solver/fluid.h solver/grid.h solver/errors.h \
 solver/reynolds.h
solver/anderson.h:
solver/energy.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/errors.h:
solver/reynolds.h:
