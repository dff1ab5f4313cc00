tests/unit/test_cycle: tests/unit/test_cycle.c solver/cycle.h \
 solver/block_gap.h solver/gap.h solver/film.h solver/fluid.h \
 solver/grid.h solver/chamber.h solver/kinematics.h solver/valve_plate.h \
 solver/piston_gap.h solver/slipper_gap.h solver/errors.h \
 tests/unit/suites.h tests/unit/testutil.h solver/fluid.h
solver/cycle.h:
solver/block_gap.h:
solver/gap.h:
solver/film.h:
solver/fluid.h:
solver/grid.h:
solver/chamber.h:
solver/kinematics.h:
solver/valve_plate.h:
solver/piston_gap.h:
solver/slipper_gap.h:
solver/errors.h:
tests/unit/suites.h:
tests/unit/testutil.h:
solver/fluid.h:
