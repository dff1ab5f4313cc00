build-asan/tests/bench/grid_study.o: tests/bench/grid_study.c \
 tests/bench/reference_states.h solver/block_gap.h solver/gap.h \
 solver/film.h solver/fluid.h solver/grid.h solver/piston_gap.h \
 solver/slipper_gap.h
tests/bench/reference_states.h:
solver/block_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/piston_gap.h:
solver/slipper_gap.h:
