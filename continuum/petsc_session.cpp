#include "continuum/petsc_session.hpp"

#include <memory>
#include <stdexcept>
#include <string>

#include <petscsys.h>

namespace granshock::continuum {

PetscSession::PetscSession(int* argc, char*** argv) {
    PetscBool up = PETSC_FALSE;
    PetscInitialized(&up);
    if (up) return;
    const PetscErrorCode ierr = PetscInitialize(argc, argv, nullptr, nullptr);
    if (ierr) throw std::runtime_error("PETSc initialisation failed (error " + std::to_string(ierr) + ")");
    // Errors come back as codes that granshock turns into exceptions; PETSc's own tracebacks on stderr
    // would only duplicate them.
    PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
    owns_ = true;
}

PetscSession::~PetscSession() {
    if (!owns_) return;
    PetscBool up = PETSC_FALSE, down = PETSC_FALSE;
    PetscInitialized(&up);
    PetscFinalized(&down);
    if (up && !down) PetscFinalize();
}

void ensure_petsc() {
    PetscBool up = PETSC_FALSE;
    PetscInitialized(&up);
    if (up) return;
    PetscBool down = PETSC_FALSE;
    PetscFinalized(&down);
    if (down) throw std::runtime_error("PETSc was already finalised in this process; it cannot be restarted");
    // Function-local static: destroyed (and PETSc finalised) at process exit, after main returns.
    static PetscSession process_session;
}

int petsc_rank() {
    ensure_petsc();
    PetscMPIInt r = 0;
    MPI_Comm_rank(PETSC_COMM_WORLD, &r);
    return r;
}

int petsc_size() {
    ensure_petsc();
    PetscMPIInt s = 1;
    MPI_Comm_size(PETSC_COMM_WORLD, &s);
    return s;
}

} // namespace granshock::continuum
