// The continuum grids (grid.hpp): uniform and stretched face positions, their validation, the scene
// keys that choose them, the fine height derived from the scene, and a short shock run on a stretched
// grid with the mass exact at every step.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "continuum/closures.hpp"
#include "continuum/fv_scheme.hpp"
#include "continuum/grid.hpp"
#include "continuum/scheme_setup.hpp"
#include "continuum/solver.hpp"
#include "shock/scene.hpp"

namespace {

using namespace granshock;
using namespace granshock::continuum;

GridSpec spec(int cells, double L, double hf, double S) {
    GridSpec g;
    g.cells = cells;
    g.length = L;
    g.fine_height = hf;
    g.stretch = S;
    return g;
}

TEST(Grid, UniformFaces) {
    const std::vector<double> z = uniform_faces(spec(8, 2.0, 0, 0));
    ASSERT_EQ(z.size(), 9u);
    for (int i = 0; i <= 8; ++i) EXPECT_DOUBLE_EQ(z[i], 0.25 * i);
    EXPECT_EQ(z.back(), 2.0);
}

TEST(Grid, StretchedFacesAreFineThenGeometric) {
    for (int cells : {60, 120, 400}) {
        const double L = 85.7, hf = 39.4, S = 4.0;
        const std::vector<double> z = stretched_faces(spec(cells, L, hf, S));
        ASSERT_EQ(static_cast<int>(z.size()), cells + 1);
        EXPECT_EQ(z.front(), 0.0);
        EXPECT_EQ(z.back(), L);
        const double h0 = z[1] - z[0];
        int m = 0;
        while (m < cells && std::abs((z[m + 1] - z[m]) - h0) < 1e-9 * h0) ++m;
        EXPECT_NEAR(z[m], hf, 1e-9 * hf) << "the uniform fine region ends at the fine height";
        // Above it a constant ratio r > 1, and the top cell about S fine widths wide.
        const double r = (z[m + 1] - z[m]) / h0;
        EXPECT_GT(r, 1.0);
        EXPECT_LE(r, max_neighbour_ratio);
        for (int i = m + 1; i + 1 < cells; ++i)
            EXPECT_NEAR((z[i + 1] - z[i]) / (z[i] - z[i - 1]), r, 1e-9) << "cell " << i;
        const double top = (z[cells] - z[cells - 1]) / h0;
        EXPECT_LE(top, S * (1 + 1e-9));
        EXPECT_GT(top, 0.9 * S); // the integer count of fine cells leaves the top a little below S
        // The fine cells are finer than a uniform grid of the same count.
        EXPECT_LT(h0, L / cells);
    }
}

TEST(Grid, StretchedFamilyHalvesEveryWidth) {
    // At a fixed stretch, doubling the cells halves every width (a convergent family).
    const std::vector<double> a = stretched_faces(spec(100, 10.0, 4.0, 6.0));
    const std::vector<double> b = stretched_faces(spec(200, 10.0, 4.0, 6.0));
    const double amax = a[100] - a[99], bmax = b[200] - b[199];
    EXPECT_NEAR(amax / bmax, 2.0, 0.05);
    EXPECT_NEAR((a[1] - a[0]) / (b[1] - b[0]), 2.0, 0.05);
}

TEST(Grid, StretchedBecomesUniformWhenCellsSuffice) {
    // 10 cells over [0, 10] with a fine region [0, 9.5]: no stretch is worth it; the grid is uniform.
    const std::vector<double> z = stretched_faces(spec(10, 10.0, 9.5, 4.0));
    for (int i = 0; i <= 10; ++i) EXPECT_NEAR(z[i], i * 1.0, 1e-12);
}

TEST(Grid, BadParametersAreClearErrors) {
    auto msg = [](const GridSpec& g) {
        try {
            stretched_faces(g);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(msg(spec(100, 10, 10, 4)).find("continuum.fine_height"), std::string::npos);
    EXPECT_NE(msg(spec(100, 10, 0, 4)).find("continuum.fine_height"), std::string::npos);
    EXPECT_NE(msg(spec(100, 10, 4, 1.0)).find("continuum.stretch"), std::string::npos);
    EXPECT_NE(msg(spec(100, 10, 4, NAN)).find("continuum.stretch"), std::string::npos);
    EXPECT_NE(msg(spec(3, 10, 4, 4)).find("at least 4 cells"), std::string::npos);
    // 8 cells, 4 of them needed to grow by 100: neighbours would differ by far more than 1.25.
    EXPECT_NE(msg(spec(8, 100, 1, 100)).find("neighbouring"), std::string::npos);
    try {
        make_faces("graded", spec(10, 1, 0.5, 2));
        ADD_FAILURE() << "unknown grid accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("known: \"adapted\", \"stretched\", \"uniform\""), std::string::npos) << e.what();
    }
}

TEST(Grid, SchemeRejectsBadFaces) {
    const Scene scene = load_scene("shock-frictionless");
    const std::unique_ptr<Closure> closure = make_closure(scene);
    SchemeSetup s = scheme_setup(scene);
    s.cells = 4;
    s.length = 1.0;
    s.faces = {0.0, 0.5, 0.4, 0.8, 1.0};
    EXPECT_THROW(Semidiscretization(*closure, s), std::invalid_argument);
    s.faces = {0.0, 0.5, 1.0};
    EXPECT_THROW(Semidiscretization(*closure, s), std::invalid_argument);
    s.faces = {0.0, 0.1, 0.3, 0.6, 1.0};
    const Semidiscretization sd(*closure, s);
    EXPECT_FALSE(sd.uniform());
    EXPECT_DOUBLE_EQ(sd.width(3), 0.4);
    EXPECT_DOUBLE_EQ(sd.centre(1), 0.2);
    EXPECT_DOUBLE_EQ(sd.min_width(), 0.1);
}

TEST(Grid, InelasticBallFlightHeight) {
    const Scene scene = load_scene("shock-frictionless");
    // An independent integration (explicit Euler, 20,000 steps per cycle, 30 cycles) gave 19.697.
    EXPECT_NEAR(inelastic_ball_flight_height(scene.drive.gamma, scene.drive.omega()), 19.70, 0.1);
    EXPECT_EQ(inelastic_ball_flight_height(0.9, 1.0), 0.0); // never leaves the plate
    // Higher drive, higher flight (same independent integration: Gamma = 2 -> 7.01, 5 -> 49.7).
    EXPECT_NEAR(inelastic_ball_flight_height(2.0, scene.drive.omega()), 7.01, 0.1);
    EXPECT_NEAR(inelastic_ball_flight_height(5.0, scene.drive.omega()), 49.7, 0.3);
    EXPECT_THROW(inelastic_ball_flight_height(-1.0, 1.0), std::invalid_argument);
}

TEST(Grid, SceneKeysChooseTheGrid) {
    const Scene u = load_scene("shock-frictionless", {{"continuum.grid", "uniform"}});
    EXPECT_EQ(u.continuum.grid, "uniform");
    EXPECT_TRUE(scheme_setup(u).faces.empty());
    EXPECT_EQ(load_scene("shock-frictionless").continuum.grid, "adapted"); // the default (starts stretched: grid_adaptation.hpp)
    const Scene s = load_scene("shock-frictionless", {{"continuum.cells", "120"}});
    EXPECT_EQ(s.continuum.fine_height, 0.0); // derived
    EXPECT_NEAR(default_fine_height(s), 19.70 + 2.0 * s.depth(), 0.1);
    const SchemeSetup ss = scheme_setup(s);
    ASSERT_EQ(ss.faces.size(), 121u);
    EXPECT_GT(ss.faces[120] - ss.faces[119], 3.0 * (ss.faces[1] - ss.faces[0]));
    // Round trip of the effective scene with the new keys.
    const Scene t = load_scene("shock-frictionless", {{"continuum.grid", "stretched"}, {"continuum.fine_height", "30"},
                                                      {"continuum.stretch", "3"}});
    const Scene t2 = parse_scene(effective_toml(t), "round trip");
    EXPECT_EQ(t2.continuum.grid, "stretched");
    EXPECT_EQ(t2.continuum.fine_height, 30.0);
    EXPECT_EQ(t2.continuum.stretch, 3.0);
    EXPECT_THROW(load_scene("shock-frictionless", {{"continuum.grid", "graded"}}), SceneError);
    EXPECT_THROW(load_scene("shock-frictionless", {{"continuum.stretch", "1"}}), SceneError);
    EXPECT_THROW(load_scene("shock-frictionless", {{"continuum.fine_height", "-1"}}), SceneError);
    EXPECT_THROW(load_scene("shock-frictionless", {{"continuum.fine_height", "100"}}), SceneError); // above the lid
    // The adapted grid starts stretched; a starting grid it cannot build names the grid the scene chose.
    for (const char* grid : {"adapted", "stretched"}) {
        try {
            scheme_setup(load_scene("shock-frictionless", {{"continuum.grid", grid}, {"continuum.cells", "10"},
                                                           {"continuum.stretch", "1000"}}));
            ADD_FAILURE() << grid << ": 10 cells with a stretch of 1000 cannot keep neighbouring widths within 1.2";
        } catch (const std::exception& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find(std::string("continuum.grid = \"") + grid + "\""), std::string::npos) << what;
            EXPECT_NE(what.find("smaller continuum.stretch"), std::string::npos) << what;
        }
    }
}

TEST(Grid, ShockRunOnStretchedGridKeepsMassExact) {
    const Scene scene = load_scene("shock-frictionless", {{"continuum.grid", "stretched"}, {"continuum.cells", "100"},
                                                          {"continuum.rtol", "1e-3"}, {"continuum.atol", "1e-5"},
                                                          {"sampling.transient_cycles", "1"}, {"sampling.cycles", "1"},
                                                          {"sampling.phases", "10"}});
    const SchemeSetup ss = scheme_setup(scene);
    double h_mass = 0; // mass per area of the run, sum n_i h_i, checked at every accepted step
    double worst = 0;
    long steps = 0;
    const Profile p = solve(scene, RunControl{}, [&](double, const std::vector<double>& U, const Semidiscretization& sd) {
        EXPECT_EQ(sd.face(1), ss.faces[1]); // a stretched grid does not move
        double m = 0;
        for (int i = 0; i < 100; ++i) m += U[static_cast<std::size_t>(i) * 3] * (ss.faces[i + 1] - ss.faces[i]);
        if (steps++ == 0) h_mass = m;
        worst = std::max(worst, std::abs(m - scene.depth()) / scene.depth());
    });
    EXPECT_GT(steps, 100);
    EXPECT_NEAR(h_mass, scene.depth(), 1e-12 * scene.depth());
    EXPECT_LT(worst, 1e-12);
    EXPECT_LT(p.stats.at("mass_relative_drift"), 1e-12);
    EXPECT_NEAR(p.stats.at("fine_height"), default_fine_height(scene), 1e-9);
    EXPECT_GT(p.stats.at("dz_max"), 3.0 * p.stats.at("dz"));
    // The profile's bins hold the layer's mass: at phase 0 the plate is lowest and the bins [0, z_max)
    // cover the whole domain but its top 1/2 sigma (dilute), so sum nu / (pi/6) * bin width = H.
    double m = 0;
    for (int b = 0; b < static_cast<int>(p.Z()); ++b) m += p.nu(0, b) * 6.0 / 3.141592653589793 * scene.sampling.bin_width;
    EXPECT_NEAR(m, scene.depth(), 2e-3 * scene.depth());
}

} // namespace
