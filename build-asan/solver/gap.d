build-asan/solver/gap.o: solver/gap.c solver/gap.h solver/film.h \
 solver/fluid.h solver/grid.h
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
