build-asan/solver/piston_gap.o: solver/piston_gap.c solver/errors.h \
 solver/piston_gap.h solver/gap.h solver/film.h solver/fluid.h \
 solver/grid.h
solver/errors.h:
solver/piston_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
