/*
 * krylov_vectors.h: compiled kernels for the serial vectors a SPGMR
 * solve orthogonalises.
 *
 * Debian 12's SUNDIALS 6.4.1 is built without optimisation: its
 * N_VDotProd_Serial keeps the loop index and the sum in memory
 * (`gdb -batch -ex "disassemble N_VDotProd_Serial"
 * /usr/lib/x86_64-linux-gnu/libsundials_nvecserial.so`; SUNDIALS before
 * 7.0 left CMAKE_BUILD_TYPE empty, LLNL/sundials#422). The classical
 * Gram-Schmidt of an elastic face's GMRES (gap_elastic_newton.c) runs in three
 * of those kernels, the dot products of one vector with the basis, their linear
 * combination and the norm: 45 % of the reference pump's elastic cycle (perf,
 * short grids), and a copy of each new basis vector (a scaling by one) another
 * 3 %. krylov_vectors_use() puts this file's versions, compiled with the
 * solver, into a vector's operations table, the way SUNDIALS lets a program
 * supply its own kernels; the vectors a solver clones from it share them.
 *
 * They compute what SUNDIALS' do, in the same order of summation, so a
 * solve gives the same result bit for bit: the speed comes from the
 * compiler, and from the dot products of four basis vectors a pass (one
 * load of x serves four sums, and four independent sums do not wait on
 * each other's additions).
 */
#ifndef SWASHGAP_KRYLOV_VECTORS_H
#define SWASHGAP_KRYLOV_VECTORS_H

#include <nvector/nvector_serial.h>

/* Installs the kernels in v's operations table (a serial vector). Its
 * fused operations are enabled with them: the dot products and the linear
 * combination are fused ones. Returns 0, or -1 where v is not serial. */
int krylov_vectors_use(N_Vector v);

#endif
