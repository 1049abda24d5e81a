// Profile files: the HDF5 round trip of every dataset and attribute, refusal to overwrite, atomic
// writes, and clear errors for files that are not profile files.
#include <filesystem>
#include <functional>
#include <limits>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include "shock/errors.hpp"
#include "shock/output_file.hpp"
#include "shock/profile_io.hpp"
#include "shock/scene.hpp"
#include "scratch_dir.hpp"

using namespace granshock;
namespace fs = std::filesystem;

namespace {

std::string temp_path(const std::string& name) {
    fs::path dir = granshock::testing::scratch_dir("granshock_profile_io");
    fs::create_directories(dir);
    fs::path p = dir / name;
    fs::remove(p);
    return p.string();
}

Field2 random_field(std::size_t P, std::size_t Z, std::mt19937_64& rng) {
    Field2 f(P, Z);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (auto& x : f.v) x = u(rng);
    return f;
}

// Standard errors: never negative (the reader refuses negative ones).
Field2 random_errors(std::size_t P, std::size_t Z, std::mt19937_64& rng) {
    Field2 f = random_field(P, Z, rng);
    for (auto& x : f.v) x = std::abs(x);
    return f;
}

Profile sample_profile(bool with_errors, bool with_theta) {
    Scene s = load_scene("shock-frictional");
    Profile p;
    p.engine = with_errors ? "md" : "continuum";
    p.scene = effective_toml(s);
    p.scene_source = s.source;
    p.granshock_version = GRANSHOCK_VERSION;
    p.phase = phase_grid(s.sampling.phases);
    p.z = z_grid(s);
    std::mt19937_64 rng(42);
    const std::size_t P = p.P(), Z = p.Z();
    p.nu = random_field(P, Z, rng);
    p.T = random_field(P, Z, rng);
    p.w = random_field(P, Z, rng);
    p.T.v[3] = std::numeric_limits<double>::quiet_NaN(); // an empty bin: T undefined
    if (with_errors) {
        p.nu_err = random_errors(P, Z, rng);
        p.T_err = random_errors(P, Z, rng);
        p.w_err = random_errors(P, Z, rng);
    }
    if (with_theta) {
        p.Theta = random_field(P, Z, rng);
        if (with_errors) p.Theta_err = random_errors(P, Z, rng);
    }
    p.phase_fine = fine_phase_grid(s.sampling.fine_phases);
    p.plate_pressure.assign(p.phase_fine.size(), 0.0);
    for (std::size_t k = 0; k < p.phase_fine.size(); ++k) p.plate_pressure[k] = 1.0 + std::sin(6.28 * p.phase_fine[k]);
    if (with_errors) p.plate_pressure_err.assign(p.phase_fine.size(), 0.01);
    p.z_cm.assign(P, 7.5);
    if (with_errors) p.z_cm_err.assign(P, 0.1);
    p.kinetic_energy.assign(P, 2.0);
    if (with_theta) p.rotational_energy.assign(P, 0.5);
    p.stats["collisions_per_grain_per_cycle_gg"] = 123.25;
    p.stats["energy_balance_residual"] = 1.5e-13;
    p.stats_text["integrator"] = "sundials-cvode";
    if (with_errors) { // an MD profile: per-cycle series of 2 replicas over 5 cycles, 2 of them transient
        p.series_first_averaged_cycle = 2;
        p.series["z_cm"] = CycleSeries{random_field(2, 5, rng), "sigma", "centre-of-mass height at phase 0"};
        p.series["collisions_gg"] = CycleSeries{random_field(2, 5, rng), "1", "grain-grain collisions in the cycle"};
    }
    return p;
}

void expect_same_field(const Field2& a, const Field2& b, const char* name) {
    ASSERT_EQ(a.P, b.P) << name;
    ASSERT_EQ(a.Z, b.Z) << name;
    ASSERT_EQ(a.v.size(), b.v.size()) << name;
    for (std::size_t i = 0; i < a.v.size(); ++i) {
        if (std::isnan(a.v[i])) EXPECT_TRUE(std::isnan(b.v[i])) << name << "[" << i << "]";
        else EXPECT_EQ(a.v[i], b.v[i]) << name << "[" << i << "]";
    }
}

std::string attr_string(hid_t obj, const char* dset, const char* name) {
    hid_t attr = H5Aopen_by_name(obj, dset, name, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(attr, 0) << dset << "@" << name;
    if (attr < 0) return {};
    hid_t type = H5Aget_type(attr);
    EXPECT_GT(H5Tis_variable_str(type), 0) << dset << "@" << name << ": h5py reads variable-length strings as str";
    char* buf = nullptr;
    H5Aread(attr, type, &buf);
    std::string s = buf ? buf : "";
    H5free_memory(buf);
    H5Tclose(type);
    H5Aclose(attr);
    return s;
}

} // namespace

TEST(ProfileIO, RoundTripsEveryDatasetAndAttribute) {
    for (bool errs : {true, false}) {
        for (bool theta : {true, false}) {
            const Profile p = sample_profile(errs, theta);
            const std::string path = temp_path("roundtrip.h5");
            write_profile(p, path, false);
            const Profile q = read_profile(path);
            EXPECT_EQ(q.engine, p.engine);
            EXPECT_EQ(q.scene, p.scene);
            EXPECT_EQ(q.scene_source, p.scene_source);
            EXPECT_EQ(q.granshock_version, p.granshock_version);
            EXPECT_EQ(q.phase, p.phase);
            EXPECT_EQ(q.z, p.z);
            expect_same_field(q.nu, p.nu, "nu");
            expect_same_field(q.T, p.T, "T");
            expect_same_field(q.w, p.w, "w");
            expect_same_field(q.nu_err, p.nu_err, "nu_err");
            expect_same_field(q.T_err, p.T_err, "T_err");
            expect_same_field(q.w_err, p.w_err, "w_err");
            expect_same_field(q.Theta, p.Theta, "Theta");
            expect_same_field(q.Theta_err, p.Theta_err, "Theta_err");
            EXPECT_EQ(q.phase_fine, p.phase_fine);
            EXPECT_EQ(q.plate_pressure, p.plate_pressure);
            EXPECT_EQ(q.plate_pressure_err, p.plate_pressure_err);
            EXPECT_EQ(q.z_cm, p.z_cm);
            EXPECT_EQ(q.z_cm_err, p.z_cm_err);
            EXPECT_EQ(q.kinetic_energy, p.kinetic_energy);
            EXPECT_EQ(q.rotational_energy, p.rotational_energy);
            EXPECT_EQ(q.stats, p.stats);
            EXPECT_EQ(q.stats_text, p.stats_text);
            EXPECT_EQ(q.series_first_averaged_cycle, p.series_first_averaged_cycle);
            ASSERT_EQ(q.series.size(), p.series.size());
            for (const auto& [name, cs] : p.series) {
                ASSERT_EQ(q.series.count(name), 1u) << name;
                expect_same_field(q.series.at(name).v, cs.v, name.c_str());
                EXPECT_EQ(q.series.at(name).units, cs.units);
                EXPECT_EQ(q.series.at(name).long_name, cs.long_name);
            }
            // The stored scene parses back into the same scene.
            EXPECT_EQ(effective_toml(parse_scene(q.scene, "stored")), p.scene);
            fs::remove(path);
        }
    }
}

TEST(ProfileIO, EveryDatasetHasUnitsLongNameAndDimensionScales) {
    const Profile p = sample_profile(true, true);
    const std::string path = temp_path("scales.h5");
    write_profile(p, path, false);
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    for (const char* d : {"phase", "z", "phase_fine", "nu", "nu_err", "T", "T_err", "w", "w_err", "Theta", "Theta_err",
                          "plate_pressure", "plate_pressure_err", "z_cm", "z_cm_err", "kinetic_energy", "rotational_energy"}) {
        EXPECT_FALSE(attr_string(f, d, "units").empty()) << d;
        EXPECT_FALSE(attr_string(f, d, "long_name").empty()) << d;
    }
    hid_t phase = H5Dopen2(f, "phase", H5P_DEFAULT), z = H5Dopen2(f, "z", H5P_DEFAULT);
    hid_t fine = H5Dopen2(f, "phase_fine", H5P_DEFAULT);
    EXPECT_GT(H5DSis_scale(phase), 0);
    EXPECT_GT(H5DSis_scale(z), 0);
    EXPECT_GT(H5DSis_scale(fine), 0);
    for (const char* d : {"nu", "T", "w", "nu_err", "Theta"}) {
        hid_t ds = H5Dopen2(f, d, H5P_DEFAULT);
        EXPECT_GT(H5DSis_attached(ds, phase, 0), 0) << d;
        EXPECT_GT(H5DSis_attached(ds, z, 1), 0) << d;
        H5Dclose(ds);
    }
    hid_t pp = H5Dopen2(f, "plate_pressure", H5P_DEFAULT);
    EXPECT_GT(H5DSis_attached(pp, fine, 0), 0);
    H5Dclose(pp);
    hid_t zc = H5Dopen2(f, "z_cm", H5P_DEFAULT);
    EXPECT_GT(H5DSis_attached(zc, phase, 0), 0);
    H5Dclose(zc);
    EXPECT_EQ(attr_string(f, ".", "engine"), "md");
    // The series: [replica, cycle] over the /series/cycle scale, with their attributes.
    hid_t cycle = H5Dopen2(f, "series/cycle", H5P_DEFAULT);
    EXPECT_GT(H5DSis_scale(cycle), 0);
    for (const char* d : {"series/z_cm", "series/collisions_gg"}) {
        hid_t ds = H5Dopen2(f, d, H5P_DEFAULT);
        EXPECT_GT(H5DSis_attached(ds, cycle, 1), 0) << d;
        H5Dclose(ds);
        EXPECT_FALSE(attr_string(f, d, "units").empty()) << d;
        EXPECT_FALSE(attr_string(f, d, "long_name").empty()) << d;
    }
    H5Dclose(cycle);
    hid_t series = H5Gopen2(f, "series", H5P_DEFAULT);
    EXPECT_GT(H5Aexists(series, "first_averaged_cycle"), 0);
    H5Gclose(series);
    H5Dclose(phase); H5Dclose(z); H5Dclose(fine);
    H5Fclose(f);
}

TEST(ProfileIO, RefusesToOverwriteWithoutForce) {
    const Profile p = sample_profile(false, false);
    const std::string path = temp_path("exists.h5");
    { std::ofstream(path) << "precious"; }
    EXPECT_THROW(write_profile(p, path, false), InputError);
    std::ifstream in(path);
    std::string content;
    in >> content;
    EXPECT_EQ(content, "precious"); // untouched
    write_profile(p, path, true);
    EXPECT_EQ(read_profile(path).engine, "continuum");
    EXPECT_THROW(check_output_path(path, false), InputError);
    EXPECT_NO_THROW(check_output_path(path, true));
    EXPECT_THROW(check_output_path("/nonexistent-dir/x.h5", true), InputError);
}

TEST(ProfileIO, FailedWriteLeavesNoFile) {
    Profile p = sample_profile(false, false);
    p.T.v.pop_back(); // inconsistent shape: the writer fails midway
    const std::string path = temp_path("broken.h5");
    EXPECT_ANY_THROW(write_profile(p, path, false));
    EXPECT_FALSE(fs::exists(path));
    for (const auto& e : fs::directory_iterator(fs::path(path).parent_path()))
        EXPECT_EQ(e.path().filename().string().find(".broken.h5.tmp"), std::string::npos) << "temporary left behind";
}

TEST(ProfileIO, WriteGoesThroughATemporaryName) {
    const std::string path = temp_path("atomic.h5");
    AtomicOutput out(path, false);
    EXPECT_NE(out.temp_path(), path);
    EXPECT_EQ(fs::path(out.temp_path()).parent_path(), fs::path(path).parent_path()); // same filesystem
    { std::ofstream(out.temp_path()) << "x"; }
    EXPECT_FALSE(fs::exists(path)); // nothing that looks complete before commit
    out.commit();
    EXPECT_TRUE(fs::exists(path));
    EXPECT_FALSE(fs::exists(out.temp_path()));
    {
        AtomicOutput abandoned(temp_path("abandoned.h5"), false);
        std::ofstream(abandoned.temp_path()) << "partial";
    } // an interrupted writer: the destructor removes the temporary
    EXPECT_FALSE(fs::exists(temp_path("abandoned.h5")));
}

TEST(ProfileIO, ReadingSomethingElseIsAClearError) {
    EXPECT_THROW(read_profile("/nonexistent.h5"), InputError);
    const std::string text = temp_path("text.h5");
    { std::ofstream(text) << "not hdf5"; }
    EXPECT_THROW(read_profile(text), InputError);
    const std::string empty = temp_path("empty.h5");
    hid_t f = H5Fcreate(empty.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    try {
        read_profile(empty);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("not a granshock profile file"), std::string::npos);
    }
}

namespace {

// Writes a valid profile, then lets `damage` change the file with the HDF5 C API.
std::string damaged_profile(const std::string& name, const std::function<void(hid_t)>& damage) {
    const std::string path = temp_path(name);
    write_profile(sample_profile(true, false), path, true);
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    damage(f);
    H5Fclose(f);
    return path;
}

void expect_input_error(const std::string& path, const std::vector<std::string>& words) {
    try {
        read_profile(path);
        ADD_FAILURE() << path << ": read without error";
    } catch (const InputError& e) {
        for (const auto& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << path << ": not an input error: " << e.what();
    }
}

void replace_dataset(hid_t f, const char* name, const std::vector<double>& v, const std::vector<hsize_t>& dims) {
    H5Ldelete(f, name, H5P_DEFAULT);
    hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t ds = H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
    H5Sclose(space);
}

} // namespace

// A damaged or hand-edited file is bad input (exit code 2, the object named), never an HDF5 failure and
// never a value the report or a comparison silently takes.
TEST(ProfileIO, ADamagedFileIsAnInputErrorNamingTheObject) {
    const Profile good = sample_profile(true, false);
    const hsize_t P = good.P(), Z = good.Z();
    expect_input_error(damaged_profile("nu-group.h5", [](hid_t f) {
                           H5Ldelete(f, "nu", H5P_DEFAULT);
                           H5Gclose(H5Gcreate2(f, "nu", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
                       }),
                       {"/nu", "not a dataset"});
    expect_input_error(damaged_profile("nu-dangling.h5", [](hid_t f) {
                           H5Ldelete(f, "nu", H5P_DEFAULT);
                           H5Lcreate_soft("/nowhere", f, "nu", H5P_DEFAULT, H5P_DEFAULT);
                       }),
                       {"/nu", "link to nothing"});
    expect_input_error(damaged_profile("stats-dataset.h5", [](hid_t f) {
                           replace_dataset(f, "stats", {1.0}, {1});
                       }),
                       {"/stats", "not a group"});
    expect_input_error(damaged_profile("negative-err.h5", [&](hid_t f) {
                           std::vector<double> v(P * Z, 0.01);
                           v[5] = -0.5;
                           replace_dataset(f, "nu_err", v, {P, Z});
                       }),
                       {"/nu_err", "-0.5", ">= 0"});
    expect_input_error(damaged_profile("no-phase-fine.h5", [](hid_t f) {
                           H5Ldelete(f, "plate_pressure_err", H5P_DEFAULT);
                           H5Ldelete(f, "phase_fine", H5P_DEFAULT);
                           replace_dataset(f, "plate_pressure", std::vector<double>(200, 1.0), {200});
                       }),
                       {"/plate_pressure", "no /phase_fine"});
    // The per-cycle series: shapes, values, the scale and the averaging attribute.
    expect_input_error(damaged_profile("series-shape.h5", [](hid_t f) {
                           replace_dataset(f, "series/z_cm", std::vector<double>(8, 1.0), {2, 4});
                       }),
                       {"/series/z_cm", "cycle=5"});
    expect_input_error(damaged_profile("series-replicas.h5", [](hid_t f) {
                           replace_dataset(f, "series/z_cm", std::vector<double>(15, 1.0), {3, 5});
                       }),
                       {"/series/", "replica=", "cycle=5"});
    expect_input_error(damaged_profile("series-nan.h5", [](hid_t f) {
                           std::vector<double> v(10, 1.0);
                           v[7] = std::numeric_limits<double>::quiet_NaN();
                           replace_dataset(f, "series/z_cm", v, {2, 5});
                       }),
                       {"/series/z_cm", "replica 1, cycle 2", "finite"});
    expect_input_error(damaged_profile("series-no-scale.h5", [](hid_t f) { H5Ldelete(f, "series/cycle", H5P_DEFAULT); }),
                       {"/series/cycle", "scale"});
    expect_input_error(damaged_profile("series-no-first.h5", [](hid_t f) {
                           hid_t g = H5Gopen2(f, "series", H5P_DEFAULT);
                           H5Adelete(g, "first_averaged_cycle");
                           H5Gclose(g);
                       }),
                       {"/series", "first_averaged_cycle"});
    expect_input_error(damaged_profile("series-dataset.h5", [](hid_t f) {
                           H5Ldelete(f, "series", H5P_DEFAULT);
                           replace_dataset(f, "series", {1.0}, {1});
                       }),
                       {"/series", "not a group"});
    expect_input_error(damaged_profile("phase-order.h5", [&](hid_t f) {
                           std::vector<double> ph = good.phase;
                           std::swap(ph[1], ph[2]);
                           replace_dataset(f, "phase", ph, {P});
                       }),
                       {"/phase", "not increasing"});
    // Attributes of several values (H5Aread would write them all into one) and of types that are no number.
    expect_input_error(damaged_profile("stats-array.h5", [](hid_t f) {
                           hid_t g = H5Gopen2(f, "stats", H5P_DEFAULT);
                           const hsize_t n = 4;
                           hid_t sp = H5Screate_simple(1, &n, nullptr);
                           hid_t a = H5Acreate2(g, "replicas_array", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
                           const double v[4] = {1, 2, 3, 4};
                           H5Awrite(a, H5T_NATIVE_DOUBLE, v);
                           H5Aclose(a);
                           H5Sclose(sp);
                           H5Gclose(g);
                       }),
                       {"replicas_array", "4 values"});
    expect_input_error(damaged_profile("engine-array.h5", [](hid_t f) {
                           H5Adelete(f, "engine");
                           hid_t t = H5Tcopy(H5T_C_S1);
                           H5Tset_size(t, 8);
                           const hsize_t n = 200;
                           hid_t sp = H5Screate_simple(1, &n, nullptr);
                           hid_t a = H5Acreate2(f, "engine", t, sp, H5P_DEFAULT, H5P_DEFAULT);
                           std::vector<char> buf(8 * 200, 'm');
                           H5Awrite(a, t, buf.data());
                           H5Aclose(a);
                           H5Sclose(sp);
                           H5Tclose(t);
                       }),
                       {"engine", "200 values"});
    expect_input_error(damaged_profile("stats-bitfield.h5", [](hid_t f) {
                           hid_t g = H5Gopen2(f, "stats", H5P_DEFAULT);
                           hid_t sp = H5Screate(H5S_SCALAR);
                           hid_t a = H5Acreate2(g, "bits", H5T_NATIVE_B8, sp, H5P_DEFAULT, H5P_DEFAULT);
                           const unsigned char b = 5;
                           H5Awrite(a, H5T_NATIVE_B8, &b);
                           H5Aclose(a);
                           H5Sclose(sp);
                           H5Gclose(g);
                       }),
                       {"bits", "neither a number nor a string"});
    // NaN errors are allowed: an MD bin no grain visited has an unknown error.
    const std::string nan_err = damaged_profile("nan-err.h5", [&](hid_t f) {
        std::vector<double> v(P * Z, 0.01);
        v[7] = std::numeric_limits<double>::quiet_NaN();
        replace_dataset(f, "T_err", v, {P, Z});
    });
    EXPECT_NO_THROW(read_profile(nan_err));
}

// The CF-style description (docs/manual.md, "Profile files"): the conventions and reduced units at the
// root, the z and fine-phase bin edges as /z_bounds and /phase_fine_bounds named by the scales' bounds
// attribute, every field with a standard error naming it in ancillary_variables, units in the grammar.
TEST(ProfileIO, FilesDescribeTheirBinsErrorsAndUnits) {
    const Profile p = sample_profile(true, true);
    const std::string path = temp_path("cf.h5");
    write_profile(p, path, false);
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_EQ(attr_string(f, ".", "Conventions"), "granshock-profile-1");
    EXPECT_NE(attr_string(f, ".", "reduced_units").find("tau: sqrt(sigma/g)"), std::string::npos);
    EXPECT_EQ(attr_string(f, "z", "bounds"), "z_bounds");
    EXPECT_EQ(attr_string(f, "phase_fine", "bounds"), "phase_fine_bounds");
    EXPECT_LE(H5Aexists_by_name(f, "phase", "bounds", H5P_DEFAULT), 0) << "the phases are instants, not bins";
    EXPECT_LE(H5Lexists(f, "phase_bounds", H5P_DEFAULT), 0);
    auto read = [&](const char* name, std::vector<hsize_t>& dims) {
        hid_t ds = H5Dopen2(f, name, H5P_DEFAULT);
        hid_t sp = H5Dget_space(ds);
        dims.assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(sp)), 0);
        H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
        std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(sp)));
        H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Sclose(sp);
        H5Dclose(ds);
        return v;
    };
    std::vector<hsize_t> dims;
    const std::vector<double> zb = read("z_bounds", dims);
    ASSERT_EQ(dims, (std::vector<hsize_t>{p.Z(), 2}));
    const double dz = load_scene("shock-frictional").sampling.bin_width;
    for (std::size_t i = 0; i < p.Z(); ++i) { // the bins the engines sample: [i dz, (i + 1) dz), exactly
        EXPECT_EQ(zb[2 * i], static_cast<double>(i) * dz) << i;
        EXPECT_EQ(zb[2 * i + 1], static_cast<double>(i + 1) * dz) << i;
    }
    const std::vector<double> fb = read("phase_fine_bounds", dims);
    const std::size_t F = p.phase_fine.size();
    ASSERT_EQ(dims, (std::vector<hsize_t>{F, 2}));
    EXPECT_EQ(fb.front(), 0.0);
    EXPECT_EQ(fb.back(), 1.0);
    for (std::size_t k = 0; k < F; ++k) EXPECT_EQ(fb[2 * k], static_cast<double>(k) / static_cast<double>(F)) << k;
    for (const char* d : {"nu", "T", "w", "Theta", "plate_pressure", "z_cm"})
        EXPECT_EQ(attr_string(f, d, "ancillary_variables"), std::string(d) + "_err") << d;
    for (const char* d : {"nu_err", "kinetic_energy", "rotational_energy", "phase", "z"})
        EXPECT_LE(H5Aexists_by_name(f, d, "ancillary_variables", H5P_DEFAULT), 0) << d;
    EXPECT_EQ(attr_string(f, "T", "units"), "sigma^2 tau^-2");
    EXPECT_EQ(attr_string(f, "w", "units"), "sigma tau^-1");
    EXPECT_EQ(attr_string(f, "plate_pressure", "units"), "m sigma^-1 tau^-2");
    EXPECT_EQ(attr_string(f, "kinetic_energy", "units"), "m tau^-2");
    EXPECT_EQ(attr_string(f, "z_bounds", "units"), "sigma");
    EXPECT_EQ(attr_string(f, "series/z_cm", "units"), "sigma");
    H5Fclose(f);
}

// The per-cycle series carry their units in the file's grammar (md/series.cpp; tests/python/
// test_profile_units.py parses them in real files), written and read back as given.
TEST(ProfileIO, SeriesUnitsRoundTrip) {
    Profile p = sample_profile(true, false);
    p.series["z_cm"].units = "m sigma^2 tau^-2";
    const std::string path = temp_path("series-units.h5");
    write_profile(p, path, false);
    EXPECT_EQ(read_profile(path).series.at("z_cm").units, "m sigma^2 tau^-2");
}

// Files of older granshocks have no bounds, ancillary_variables or conventions: they read as before. New
// bounds are checked against their scale: shape, each bin around its centre, bins in order.
TEST(ProfileIO, BinBoundsAreOptionalButChecked) {
    const Profile good = sample_profile(true, false);
    const hsize_t Z = good.Z(), F = good.phase_fine.size();
    const std::string old = damaged_profile("older.h5", [](hid_t f) {
        H5Ldelete(f, "z_bounds", H5P_DEFAULT);
        H5Ldelete(f, "phase_fine_bounds", H5P_DEFAULT);
        H5Adelete_by_name(f, "z", "bounds", H5P_DEFAULT);
        H5Adelete_by_name(f, "phase_fine", "bounds", H5P_DEFAULT);
        H5Adelete_by_name(f, "nu", "ancillary_variables", H5P_DEFAULT);
        H5Adelete(f, "Conventions");
        H5Adelete(f, "reduced_units");
    });
    const Profile q = read_profile(old);
    EXPECT_EQ(q.z, good.z);
    EXPECT_EQ(q.nu.v, good.nu.v);
    auto edges = [](const std::vector<double>& c, double h) {
        std::vector<double> b;
        for (std::size_t i = 0; i < c.size(); ++i) {
            b.push_back(c[i] - h / 2);
            b.push_back(c[i] + h / 2);
        }
        return b;
    };
    const double dz = good.z[1] - good.z[0];
    expect_input_error(damaged_profile("zb-shape.h5", [&](hid_t f) {
                           replace_dataset(f, "z_bounds", edges(good.z, dz), {2, Z});
                       }),
                       {"/z_bounds", "not [z=", ", 2]"});
    expect_input_error(damaged_profile("zb-centre.h5", [&](hid_t f) {
                           std::vector<double> b = edges(good.z, dz);
                           b[2 * 5] += dz; // bin 5 starts above its centre
                           b[2 * 5 + 1] += dz;
                           replace_dataset(f, "z_bounds", b, {Z, 2});
                       }),
                       {"/z_bounds[5]", "not a bin around /z[5]"});
    expect_input_error(damaged_profile("zb-overlap.h5", [&](hid_t f) {
                           std::vector<double> b = edges(good.z, dz);
                           b[2 * 3] -= 0.75 * dz; // bin 3 reaches into bin 2
                           replace_dataset(f, "z_bounds", b, {Z, 2});
                       }),
                       {"/z_bounds[3]", "bins overlap or are out of order"});
    expect_input_error(damaged_profile("fb-range.h5", [&](hid_t f) {
                           std::vector<double> b = edges(good.phase_fine, 1.0 / static_cast<double>(F));
                           b[0] = -0.01;
                           replace_dataset(f, "phase_fine_bounds", b, {F, 2});
                       }),
                       {"/phase_fine_bounds[0]", "inside [0, 1]"});
    expect_input_error(damaged_profile("conventions-number.h5", [](hid_t f) {
                           H5Adelete(f, "Conventions");
                           hid_t sp = H5Screate(H5S_SCALAR);
                           hid_t a = H5Acreate2(f, "Conventions", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
                           const double v = 1.10;
                           H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
                           H5Aclose(a);
                           H5Sclose(sp);
                       }),
                       {"Conventions", "not a string"});
}
