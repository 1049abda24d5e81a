#pragma once
// Compiled replacements for the hot inner loops SUNDIALS runs on our behalf: serial N_Vector
// operations, band-matrix copy/zero/shift, and a band LU linear solver.
//
// Why: the Debian build of SUNDIALS 6.4 is compiled without optimisation (every loop spills its
// indices to the stack; see the disassembly of SUNDlsMat_bandGBTRS). Measured with callgrind on the
// default shock scene (200 cells, CVODE BDF): the library's band back-substitution alone took 23 % of
// all instructions, its vector operations 25 %, band factorisation and matrix ops 10 % - more than the
// physics right-hand side (33 %). The same arithmetic compiled with our flags costs a fraction.
//
// The replacements compute exactly what the library's operations are documented to compute (same
// formulas, same order of summation in the reductions), so CVODE's algorithm is unchanged; they are
// installed into a vector's or matrix's ops table, and clones inherit them.
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

namespace granshock::continuum {

// Overrides the element-wise operations and reductions of a serial N_Vector (N_VNew_Serial) with
// compiled loops and enables the fused linear combination / scale-add-multi operations.
// Throws std::invalid_argument if v is not a serial vector.
void install_fast_serial_ops(N_Vector v);

// Overrides zero, copy, scale-add-identity and clone of a band SUNMatrix (SUNBandMatrix) whose
// storage upper bandwidth is mu + ml (as SUNBandMatrix allocates it for LU fill-in).
// Throws std::invalid_argument if A is not a band matrix.
void install_fast_band_ops(SUNMatrix A);

// A direct SUNLinearSolver for band matrices: LU with partial pivoting in place in the band storage
// (fill-in goes into the extra upper diagonals SUNBandMatrix reserves), then forward and back
// substitution (the arithmetic is continuum/band_lu.hpp). Setup returns a positive flag (recoverable, like SUNLinSol_Band) for a zero pivot.
// The caller frees it with SUNLinSolFree.
SUNLinearSolver make_band_lu_solver(N_Vector y, SUNMatrix A, SUNContext ctx);

} // namespace granshock::continuum
