build-asan/solver/fluid.o: solver/fluid.c solver/fluid.h
solver/fluid.h:
