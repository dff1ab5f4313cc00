build-asan/solver/anderson.o: solver/anderson.c solver/anderson.h
solver/anderson.h:
