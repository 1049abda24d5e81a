#pragma once
// PETSc (and through it MPI) is initialised once per process and finalised once, at the end.
//
//   int main(int argc, char** argv) { granshock::continuum::PetscSession petsc(&argc, &argv); ... }
//
// makes main() own the lifetime (command-line options such as -log_view then reach PETSc). Library code
// that needs PETSc calls ensure_petsc(): it does nothing when a session is active, and otherwise starts
// one that lives until process exit. MPI cannot be re-initialised after MPI_Finalize, so a session is
// never ended early: only the outermost owner finalises.
namespace granshock::continuum {

class PetscSession {
public:
    // Initialises PETSc unless it already is; argc/argv may be null. Throws std::runtime_error on failure.
    explicit PetscSession(int* argc = nullptr, char*** argv = nullptr);
    PetscSession(const PetscSession&) = delete;
    PetscSession& operator=(const PetscSession&) = delete;
    ~PetscSession(); // finalises PETSc if this session initialised it
    bool owns() const { return owns_; }

private:
    bool owns_ = false;
};

// Makes sure PETSc is initialised (a process-lifetime session if none is active).
void ensure_petsc();

// Rank and size of PETSC_COMM_WORLD (after ensure_petsc()).
int petsc_rank();
int petsc_size();

} // namespace granshock::continuum
