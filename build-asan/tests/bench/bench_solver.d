build-asan/tests/bench/bench_solver.o: tests/bench/bench_solver.c \
 tests/bench/reference_states.h solver/block_gap.h solver/gap.h \
 solver/film.h solver/fluid.h solver/grid.h solver/piston_gap.h \
 solver/slipper_gap.h solver/reynolds.h
tests/bench/reference_states.h:
solver/block_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/piston_gap.h:
solver/slipper_gap.h:
solver/reynolds.h:
