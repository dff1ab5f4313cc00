build-asan/solver/block_gap.o: solver/block_gap.c solver/block_gap.h \
 solver/gap.h solver/film.h solver/fluid.h solver/grid.h solver/errors.h
solver/block_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/errors.h:
