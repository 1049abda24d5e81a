// Bad situations give clear errors: unknown names, impossible geometry, a stalled run, and the
// registries and limiters behave as documented.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/initial_state.hpp"
#include "continuum/integrator.hpp"
#include "continuum/limiters.hpp"
#include "continuum/petsc_session.hpp"
#include "continuum/scheme_setup.hpp"
#include "continuum/solver.hpp"
#include "continuum/grid.hpp"
#include "shock/errors.hpp"
#include "shock/scene.hpp"
#include "continuum_test_setup.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

Scene small_scene(std::vector<std::pair<std::string, std::string>> ov = {}) {
    std::vector<std::pair<std::string, std::string>> base = {
        {"continuum.cells", "60"}, {"sampling.transient_cycles", "0"}, {"sampling.cycles", "1"},
        {"sampling.phases", "4"}, {"sampling.fine_phases", "10"}};
    base.insert(base.end(), ov.begin(), ov.end());
    return load_scene("shock-frictionless", base);
}

template <class E, class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    }
    return "(no exception)";
}

TEST(ContinuumErrors, UnknownNamesAreRejectedByName) {
    Scene s = small_scene();
    s.continuum.integrator = "rk45";
    std::string m = message_of<std::invalid_argument>([&] { solve(s, RunControl{}); });
    EXPECT_NE(m.find("continuum.integrator = \"rk45\""), std::string::npos) << m;
    EXPECT_NE(m.find("sundials"), std::string::npos) << m;

    s = small_scene();
    s.continuum.limiter = "superbee2";
    m = message_of<std::invalid_argument>([&] { solve(s, RunControl{}); });
    EXPECT_NE(m.find("continuum.limiter = \"superbee2\""), std::string::npos) << m;
    EXPECT_NE(m.find("minmod"), std::string::npos) << m;

    s = small_scene();
    s.continuum.plate_bc = "sticky";
    m = message_of<std::invalid_argument>([&] { solve(s, RunControl{}); });
    EXPECT_NE(m.find("continuum.plate_bc = \"sticky\""), std::string::npos) << m;
}

TEST(ContinuumErrors, ImpossibleGeometry) {
    // A lid too low for the slab (bypassing the scene validator, which also rejects it).
    Scene s = small_scene();
    s.continuum.lid_height = 10.0;
    const std::string m = message_of<std::invalid_argument>([&] { solve(s, RunControl{}); });
    EXPECT_NE(m.find("does not fit below the lid"), std::string::npos) << m;

    const std::unique_ptr<Closure> cl = make_closure(s);
    SchemeSetup bad;
    bad.cells = 3;
    bad.length = 60;
    bad.n_floor = 1e-6;
    bad.limiter = find_limiter("minmod");
    bad.gravity = [](double) { return -1.0; };
    EXPECT_THROW(Semidiscretization(*cl, bad), std::invalid_argument);
    bad.cells = 50;
    bad.n_floor = 0.0;
    EXPECT_THROW(Semidiscretization(*cl, bad), std::invalid_argument);
}

TEST(ContinuumErrors, StalledRunNamesPhaseCellAndState) {
    const Scene s = small_scene();
    SolveLimits lim;
    lim.max_steps_per_cycle = 20;
    const std::string m = message_of<std::runtime_error>([&] { solve(s, RunControl{}, StepObserver{}, lim); });
    EXPECT_NE(m.find("continuum solver (sundials) failed"), std::string::npos) << m;
    EXPECT_NE(m.find("cycle 0"), std::string::npos) << m;
    EXPECT_NE(m.find("ft = "), std::string::npos) << m;
    EXPECT_NE(m.find("more than 20 steps"), std::string::npos) << m;
    EXPECT_NE(m.find("cell "), std::string::npos) << m;
    EXPECT_NE(m.find("T = "), std::string::npos) << m;
}

TEST(ContinuumErrors, InadmissibleStatesAreRecoverableNotCrashes) {
    const Scene s = small_scene();
    const std::unique_ptr<Closure> cl = make_closure(s);
    SchemeSetup ss;
    ss.cells = 20;
    ss.length = 60;
    ss.n_floor = 1e-6;
    ss.limiter = find_limiter("minmod");
    ss.gravity = [](double) { return -1.0; };
    const Semidiscretization sd(*cl, ss);
    std::vector<double> U = settled_slab(sd, SlabSpec{s.depth()}), F(U.size());
    EXPECT_TRUE(sd.rhs(0.0, U.data(), F.data()));
    U[5 * 3 + 2] = 0.4 * U[5 * 3 + 1]; // E < kinetic energy: T < 0 in cell 5
    U[5 * 3 + 1] = 3.0;
    EXPECT_FALSE(sd.rhs(0.0, U.data(), F.data()));
    EXPECT_EQ(sd.last_bad_state().cell, 5);
    EXPECT_NE(sd.describe(sd.last_bad_state()).find("T <= 0 in cell 5"), std::string::npos) << sd.describe(sd.last_bad_state());
    U = settled_slab(sd, SlabSpec{s.depth()});
    U[0] = 0.66 * 6.0 / 3.141592653589793; // beyond random close packing
    EXPECT_FALSE(sd.rhs(0.0, U.data(), F.data()));
    EXPECT_NE(sd.describe(sd.last_bad_state()).find("nu >= nu_max"), std::string::npos);
    U[0] = std::nan("");
    EXPECT_FALSE(sd.rhs(0.0, U.data(), F.data()));
    EXPECT_FALSE(sd.check(0.0, U.data()));
}

TEST(ContinuumErrors, IntegratorFailureIsReported) {
    // A minimum step far above what the layer's acoustics allow: CVODE must give up with a reason.
    const Scene s = small_scene();
    const std::unique_ptr<Closure> cl = make_closure(s);
    SchemeSetup ss;
    ss.cells = 40;
    ss.length = 60;
    ss.n_floor = 1e-6;
    ss.limiter = find_limiter("minmod");
    ss.gravity = [](double) { return -4.0; };
    const Semidiscretization sd(*cl, ss);
    IntegratorSetup is;
    is.U0 = settled_slab(sd, SlabSpec{s.depth(), 0.5, 1.0});
    is.rtol = 1e-12;
    is.atol = 1e-14;
    is.dt_min = 0.5;
    is.dt_max = 1.0;
    auto integ = make_integrator("sundials", sd, is);
    const std::string m = message_of<std::runtime_error>([&] { for (int k = 0; k < 100; ++k) integ->step(); });
    EXPECT_NE(m.find("CVODE failed"), std::string::npos) << m;
}

TEST(ContinuumIntegrators, AFailedStepRestartsFromTheLastAcceptedState) {
    // The enskog closure with two-temperature friction on the frictional default scene: in the first
    // flight CVODE cannot keep a near-vacuum cell's thermal energy positive with the history it has
    // (it stopped there with "unable to satisfy inequality constraints"); restarted at order 1 from the
    // last accepted state, the run goes on. If a change elsewhere moves this case off the failure,
    // restarts becomes 0 and this test needs another failing case, not a looser check.
    const Scene s = load_scene("shock-frictional", {{"continuum.closure", "enskog"},
                                                    {"continuum.friction", "two-temperature"},
                                                    {"sampling.transient_cycles", "1"},
                                                    {"sampling.cycles", "1"}});
    const Profile p = solve(s, RunControl{});
    EXPECT_GE(p.stats.at("solver_restarts"), 1.0);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-9);
    for (std::size_t i = 0; i < p.T.v.size(); ++i)
        if (p.nu.v[i] > 0) { // bins below the plate hold no material
            EXPECT_GT(p.T.v[i], 0.0) << "bin " << i;
        }
}

TEST(ContinuumLimiters, RegistryAndTvdBound) {
    const auto names = limiter_names();
    for (const char* n : {"mc", "minmod", "vanleer"}) EXPECT_NE(std::find(names.begin(), names.end(), n), names.end());
    EXPECT_THROW(find_limiter("nope"), std::invalid_argument);
    const SlopeLimiter mm = find_limiter("minmod");
    EXPECT_EQ(mm(1.0, 2.0), 1.0);
    EXPECT_EQ(mm(-3.0, -2.0), -2.0);
    EXPECT_EQ(mm(1.0, -2.0), 0.0);
    EXPECT_EQ(find_limiter("mc")(1.0, 5.0), 2.0);
    EXPECT_EQ(find_limiter("mc")(1.0, 1.5), 1.25);
    EXPECT_DOUBLE_EQ(find_limiter("vanleer")(1.0, 3.0), 1.5);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (const auto& n : names) {
        const SlopeLimiter L = find_limiter(n);
        for (int k = 0; k < 10000; ++k) {
            const double a = u(rng), b = u(rng), s = L(a, b);
            if (a * b <= 0) EXPECT_EQ(s, 0.0) << n;
            else {
                EXPECT_GE(s * a, 0.0) << n;
                EXPECT_LE(std::abs(s), 2.0 * std::min(std::abs(a), std::abs(b)) * (1 + 1e-15)) << n;
            }
        }
    }
    register_limiter("test-zero", [](double, double) { return 0.0; });
    EXPECT_EQ(find_limiter("test-zero")(1.0, 1.0), 0.0);
}

TEST(ContinuumIntegrators, RegistryNamesAllBackends) {
    const auto n = integrator_names();
    for (const char* k : {"explicit", "petsc", "sundials"}) EXPECT_NE(std::find(n.begin(), n.end(), k), n.end());
}

// The scene (shock/, which cannot see continuum/) keeps its own lists of the model names it accepts;
// each must be exactly its registry's built-ins, or a scene could name a model no registry builds, or
// a new model stay unreachable from scenes. The scene's list is read from its error for a bad name.
std::vector<std::string> scene_accepts(const std::string& key) {
    try {
        load_scene("shock-frictional", {{key, "no-such-model"}});
    } catch (const SceneError& e) {
        const std::string m = e.what();
        const std::size_t at = m.find("must be one of ");
        if (at == std::string::npos) return {"(no list in: " + m + ")"};
        std::vector<std::string> names;
        for (std::size_t q = m.find('"', at); q != std::string::npos; q = m.find('"', q)) {
            const std::size_t end = m.find('"', q + 1);
            if (end == std::string::npos) break;
            names.push_back(m.substr(q + 1, end - q - 1));
            q = end + 1;
        }
        std::sort(names.begin(), names.end());
        return names;
    }
    return {"(accepted)"};
}

TEST(ContinuumRegistries, TheSceneAcceptsExactlyTheRegisteredModels) {
    auto built_ins = [](std::vector<std::string> v) { // other tests may register "test-..." models
        v.erase(std::remove_if(v.begin(), v.end(), [](const std::string& n) { return n.rfind("test-", 0) == 0; }), v.end());
        std::sort(v.begin(), v.end());
        return v;
    };
    EXPECT_EQ(scene_accepts("continuum.grid"), built_ins(grid_names()));
    EXPECT_EQ(scene_accepts("continuum.integrator"), built_ins(integrator_names()));
    EXPECT_EQ(scene_accepts("continuum.limiter"), built_ins(limiter_names()));
    EXPECT_EQ(scene_accepts("continuum.closure"), built_ins(closure_set_names()));
    EXPECT_EQ(scene_accepts("continuum.restitution"), built_ins(restitution_names()));
    EXPECT_EQ(scene_accepts("continuum.friction"), built_ins(friction_model_names()));
    EXPECT_EQ(scene_accepts("continuum.plate_bc"), built_ins(plate_condition_names()));
    // The explicit integrator has no registry: it must build and step every scheme the scene accepts.
    const Scene sc = load_scene("shock-frictionless");
    const auto closure = make_closure(sc);
    const Semidiscretization sd(*closure, test_support::scheme_setup_for_test(40, 60.0));
    const std::vector<std::string> schemes = scene_accepts("continuum.explicit_scheme");
    EXPECT_EQ(schemes.size(), 2u);
    for (const std::string& scheme : schemes) {
        IntegratorSetup is;
        is.U0 = settled_slab(sd, SlabSpec{sc.depth(), 0.5, 1.0});
        is.explicit_scheme = scheme;
        auto integ = make_integrator("explicit", sd, is);
        integ->step();
        EXPECT_GT(integ->time(), 0.0) << scheme;
    }
}

TEST(ContinuumPetsc, SessionIsIdempotent) {
    ensure_petsc();
    PetscSession inner; // PETSc is already up: this session must not own (or finalise) it
    EXPECT_FALSE(inner.owns());
    EXPECT_GE(petsc_size(), 1);
}

} // namespace
