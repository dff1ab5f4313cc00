build-asan/solver/errors.o: solver/errors.c solver/errors.h
solver/errors.h:
