// `mpiexec -n 2` with the PETSc backend reproduces the serial run to 1e-10. The test runs the scene
// serially, then re-launches this executable under mpiexec with two ranks in worker mode (environment
// variable GS_CONTINUUM_PARALLEL_OUT), which writes the profile of rank 0 to a file, and compares.
#include <gtest/gtest.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "continuum/petsc_session.hpp"
#include "continuum/solver.hpp"
#include "shock/scene.hpp"

extern char** environ;

namespace {

using namespace granshock;

Profile parallel_case() {
    const Scene s = load_scene("shock-frictionless", {{"continuum.integrator", "petsc"}, {"continuum.cells", "80"},
                                                      // two transient cycles: the grid adapts once, on every rank alike
                                                      {"sampling.transient_cycles", "2"}, {"sampling.cycles", "1"},
                                                      {"sampling.phases", "8"}, {"sampling.fine_phases", "40"}});
    return continuum::solve(s, RunControl{});
}

std::vector<double> flatten(const Profile& p) {
    std::vector<double> v = p.nu.v;
    v.insert(v.end(), p.T.v.begin(), p.T.v.end());
    v.insert(v.end(), p.w.v.begin(), p.w.v.end());
    v.insert(v.end(), p.plate_pressure.begin(), p.plate_pressure.end());
    v.insert(v.end(), p.z_cm.begin(), p.z_cm.end());
    return v;
}

int run_mpiexec(const std::string& out) {
    char exe[4096];
    const ssize_t len = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (len <= 0) return -1;
    exe[len] = '\0';
    // The parent is an MPI singleton; its OMPI_/PMIX_ variables must not leak into the new job.
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
        const std::string kv = *e;
        if (kv.rfind("OMPI_", 0) == 0 || kv.rfind("PMIX_", 0) == 0 || kv.rfind("OPAL_", 0) == 0) continue;
        env.push_back(kv);
    }
    env.push_back("OMPI_ALLOW_RUN_AS_ROOT=1");
    env.push_back("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1");
    env.push_back("GS_CONTINUUM_PARALLEL_OUT=" + out);
    std::vector<char*> envp;
    for (auto& s : env) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::string a0 = "mpiexec", a1 = "-n", a2 = "2", a3 = "--oversubscribe", a5 = "--gtest_filter=ContinuumParallel.*";
    std::string a4 = exe;
    std::vector<char*> argv = {a0.data(), a1.data(), a2.data(), a3.data(), a4.data(), a5.data(), nullptr};
    pid_t pid;
    if (posix_spawnp(&pid, "mpiexec", nullptr, nullptr, argv.data(), envp.data()) != 0) return -1;
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ContinuumParallel, TwoRanksReproduceSerial) {
    if (const char* out = std::getenv("GS_CONTINUUM_PARALLEL_OUT")) {
        // Worker mode, inside mpiexec: every rank solves; rank 0 writes.
        const Profile p = parallel_case();
        ASSERT_EQ(p.stats.at("mpi_ranks"), 2.0);
        ASSERT_EQ(p.stats.at("grid_adaptations"), 1.0);
        if (continuum::petsc_rank() == 0) {
            std::FILE* f = std::fopen(out, "w");
            ASSERT_NE(f, nullptr);
            for (double v : flatten(p)) std::fprintf(f, "%.17g\n", v);
            std::fclose(f);
        }
        return;
    }
    ASSERT_EQ(continuum::petsc_size(), 1);
    const Profile serial = parallel_case();
    const std::string out = ::testing::TempDir() + "continuum_parallel_" + std::to_string(getpid()) + ".txt";
    std::remove(out.c_str());
    ASSERT_EQ(run_mpiexec(out), 0) << "mpiexec -n 2 worker failed";
    std::ifstream in(out);
    std::vector<double> par;
    for (double v; in >> v;) par.push_back(v);
    std::remove(out.c_str());
    const std::vector<double> ser = flatten(serial);
    ASSERT_EQ(par.size(), ser.size());
    double worst = 0;
    for (std::size_t k = 0; k < ser.size(); ++k)
        worst = std::max(worst, std::abs(par[k] - ser[k]) / std::max(1.0, std::abs(ser[k])));
    std::printf("two ranks vs serial: largest difference %.3e (relative to max(1, |value|))\n", worst);
    EXPECT_LT(worst, 1e-10);
}

} // namespace
