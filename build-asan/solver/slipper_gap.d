build-asan/solver/slipper_gap.o: solver/slipper_gap.c solver/errors.h \
 solver/slipper_gap.h solver/gap.h solver/film.h solver/fluid.h \
 solver/grid.h
solver/errors.h:
solver/slipper_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
