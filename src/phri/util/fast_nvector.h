// Optimised arithmetic kernels for SUNDIALS serial N_Vectors.
//
// Why: Debian's libsundials 6.4.1 (the system package this project links) is compiled without
// optimisation: its serial vector kernels spill every variable to the stack. For the small
// systems phri integrates (2-11 states, restarted at every controller sample) those kernels are
// most of the CVODES time. UseOptimizedSerialKernels() swaps the arithmetic entries of a serial
// vector's operation table for kernels built with phri's own flags; vectors cloned from it
// (N_VClone copies the table: every vector CVODES allocates from the template given to CVodeInit)
// inherit them. Constructors, destructors and data access stay SUNDIALS' own.
//
// The kernels take the same special cases as SUNDIALS' serial implementation (z = x + y when
// a = b = 1, c(x + y) when a = b, in-place axpy, ...) with the same operation order, so results are
// bit-identical to the library's (tests/core/fast_nvector_test.cc compares every kernel).
#pragma once

#include <sundials/sundials_nvector.h>

namespace phri {

/// Installs the kernels on `v`, which must be a serial vector (N_VGetVectorID ==
/// SUNDIALS_NVEC_SERIAL; anything else is left untouched). Call it on the template before
/// CVodeInit. Fused and vector array operations are installed too (as by N_VEnableFusedOps_Serial).
/// Returns false if `v` is not a serial vector.
bool UseOptimizedSerialKernels(N_Vector v);

}  // namespace phri
