"""Tests of python/granshock: profile files made by the granshock binary, read back with open_profile,
and compare() checked against what `granshock compare` writes to metrics.json.

The binary is $GRANSHOCK_BINARY (default build/cli/granshock under the repository root); the tests skip
only if it does not exist."""
import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

import granshock

from conftest import run  # the profiles themselves: the session fixture `files` of conftest.py

FIELDS = ("nu", "T", "w")


@pytest.fixture(scope="session")
def md(files):
    return granshock.open_profile(files["md"])


@pytest.fixture(scope="session")
def cont(files):
    return granshock.open_profile(files["continuum"])


def test_dims_and_coords(md, cont):
    for ds in (md, cont):
        assert isinstance(ds, xr.Dataset)
        assert ds.sizes["phase"] == 10 and ds.sizes["z"] == 86 and ds.sizes["bnds"] == 2
        assert ds.sizes["phase_fine"] > ds.sizes["phase"]
        for c in ("phase", "z", "phase_fine"):
            assert c in ds.coords
            assert ds[c].attrs["units"] and ds[c].attrs["long_name"]
        assert ds["z"].attrs["units"] == "sigma"
        np.testing.assert_allclose(ds["z"].values, np.arange(86) + 0.5)
        assert np.all((ds["phase"].values >= 0) & (ds["phase"].values < 1))
        for f in FIELDS:
            assert ds[f].dims == ("phase", "z")
        for s in ("z_cm", "kinetic_energy"):
            assert ds[s].dims == ("phase",)
        assert ds["plate_pressure"].dims == ("phase_fine",)


def test_md_variables_units_and_ancillary(md, cont):
    for f in ("nu", "T", "w", "nu_vol", "z_cm", "plate_pressure"):
        assert md[f].attrs["ancillary_variables"] == f + "_err"
        assert md[f + "_err"].dims == md[f].dims
        assert md[f + "_err"].attrs["units"] == md[f].attrs["units"]
        assert "ancillary_variables" not in md[f + "_err"].attrs
    assert md["nu"].attrs["units"] == "1" and md["nu"].attrs["long_name"] == "volume fraction"
    assert md["T"].attrs["units"] == "sigma^2 tau^-2"
    for name, v in list(md.data_vars.items()) + list(cont.data_vars.items()):
        assert "units" in v.attrs and "long_name" in v.attrs, name
    assert not any(k.endswith("_err") for k in cont.data_vars)
    assert not any("ancillary_variables" in v.attrs for v in cont.data_vars.values())


def test_z_bounds(md, cont):
    for ds in (md, cont):
        assert ds["z"].attrs["bounds"] == "z_bounds"
        b = ds["z_bounds"]
        assert b.dims == ("z", "bnds")
        np.testing.assert_allclose(b.values[:, 0], ds["z"].values - 0.5)
        np.testing.assert_allclose(b.values[:, 1], ds["z"].values + 0.5)
        assert b.attrs["units"] == "sigma"
        f = ds["phase_fine_bounds"]
        assert ds["phase_fine"].attrs["bounds"] == "phase_fine_bounds" and f.dims == ("phase_fine", "bnds")
        assert f.values[0, 0] == 0.0 and f.values[-1, 1] == 1.0
        assert "bounds" not in ds["phase"].attrs  # the phases are instants, not bins
    assert md.attrs["Conventions"] == "granshock-profile-1" and "tau" in md.attrs["reduced_units"]


def test_z_bounds_come_from_the_file(files, md, tmp_path):
    with h5py.File(files["md"], "r") as f:
        np.testing.assert_array_equal(md["z_bounds"].values, f["z_bounds"][()])
    # An older file, without bounds or conventions: z_bounds computed from the centres, the same edges.
    old = tmp_path / "older.h5"
    old.write_bytes(Path(files["md"]).read_bytes())
    with h5py.File(old, "r+") as f:
        del f["z_bounds"], f["phase_fine_bounds"]
        del f.attrs["Conventions"], f.attrs["reduced_units"]
    ds = granshock.open_profile(old)
    assert "phase_fine_bounds" not in ds and "Conventions" not in ds.attrs
    np.testing.assert_allclose(ds["z_bounds"].values, md["z_bounds"].values, rtol=0, atol=1e-12)
    # Bounds of the wrong shape are a damaged file.
    bad = tmp_path / "bad.h5"
    bad.write_bytes(Path(files["md"]).read_bytes())
    with h5py.File(bad, "r+") as f:
        zb = f["z_bounds"][()]
        del f["z_bounds"]
        f["z_bounds"] = zb.T
    with pytest.raises(granshock.ProfileError, match="z_bounds"):
        granshock.open_profile(bad)


def test_root_and_stats_attrs(md, cont, files):
    assert md.attrs["engine"] == "md" and cont.attrs["engine"] == "continuum"
    for ds, path in ((md, files["md"]), (cont, files["continuum"])):
        assert ds.attrs["scene"].startswith("# Effective scene")
        assert "shock scene" in ds.attrs["scene_source"]
        assert isinstance(ds.attrs["granshock_version"], str) and ds.attrs["granshock_version"]
        with h5py.File(path, "r") as f:
            names = set(f["stats"].attrs.keys())
        st = granshock.stats(ds)
        assert set(st) == names and len(names) > 10
        for k in names:
            assert ds.attrs["stats_" + k] == st[k]
    assert md.attrs["stats_blocks"] == 3
    assert isinstance(md.attrs["stats_md_error_method"], str)
    assert cont.attrs["stats_cells"] == 100


def test_empty_md_bins_are_nan(md, files):
    empty = md["nu"].values == 0
    assert empty.any() and not empty.all()
    raw = granshock.open_profile(files["md"], mask_empty=False)
    for f in ("T", "w", "T_err", "w_err"):
        v = md[f].values
        assert np.isnan(v[empty]).all(), f
        assert np.isfinite(v[~empty]).all(), f
        assert (raw[f].values[empty] == 0).all(), f
        np.testing.assert_array_equal(v[~empty], raw[f].values[~empty])
    for f in ("nu", "nu_err", "nu_vol", "nu_vol_err"):
        assert np.isfinite(md[f].values).all(), f


def test_frictional_theta(files):
    ds = granshock.open_profile(files["md_frictional"])
    assert ds["Theta"].dims == ("phase", "z")
    assert ds["Theta"].attrs["ancillary_variables"] == "Theta_err"
    assert "rotational_energy" in ds and ds["rotational_energy"].dims == ("phase",)
    empty = ds["nu"].values == 0
    assert np.isnan(ds["Theta"].values[empty]).all() and np.isnan(ds["Theta_err"].values[empty]).all()
    assert np.isfinite(ds["Theta"].values[~empty]).all()


def test_series_of_md_files(files, md):
    s = granshock.open_series(files["md"])
    assert s.attrs["first_averaged_cycle"] == 2
    assert s["z_cm"].dims == ("replica", "cycle")
    assert s.sizes == {"replica": 1, "cycle": 5}
    assert list(s["cycle"].values) == [0, 1, 2, 3, 4]
    assert list(s["averaged"].values) == [False, False, True, True, True]
    for name in ("collisions_gg", "collisions_gp", "collisions_gw", "plate_impulse", "z_cm", "kinetic_energy",
                 "rotational_energy", "slab_fraction_max"):
        assert name in s, name
        assert s[name].attrs["units"] and s[name].attrs["long_name"], name
    # The averaged cycles' z_cm at phase 0 is the profile's z_cm at phase 0 (the same snapshots).
    zc = s["z_cm"].where(s["averaged"], drop=True).mean().item()
    assert zc == pytest.approx(md["z_cm"].values[0], rel=1e-12)
    # Every collision of the run is in one cycle.
    total = sum(s[n].values.sum() for n in ("collisions_gg", "collisions_gp", "collisions_gw"))
    assert total == granshock.stats(md)["collisions"]
    assert "series" not in md and not any(v.startswith("series") for v in md.data_vars)
    sf = granshock.open_series(files["md_frictional"])
    # The grains start without spin; collisions with friction spin them up from the first cycle on.
    assert (sf["rotational_energy"].values[:, 0] == 0).all()
    assert (sf["rotational_energy"].values[:, 1:] > 0).all()


def test_continuum_has_no_series(files):
    s = granshock.open_series(files["continuum"])
    assert len(s.data_vars) == 0


def test_damaged_series_is_a_profile_error(files, tmp_path):
    bad = tmp_path / "bad_series.h5"
    bad.write_bytes(Path(files["md"]).read_bytes())
    with h5py.File(bad, "r+") as f:
        del f["series/cycle"]
    with pytest.raises(granshock.ProfileError, match="series/cycle"):
        granshock.open_series(bad)


def test_continuum_not_masked(cont):
    for f in FIELDS:
        assert np.isfinite(cont[f].values).all()


def test_compare_matches_granshock_compare(files, md, cont, tmp_path):
    report = tmp_path / "report"
    run("compare", "--report", report, files["continuum"], files["md"])
    metrics = json.loads((report / "metrics.json").read_text())
    c = metrics["comparisons"][0]
    assert c["kind"] == "md_vs_continuum" and c["a"] == 0 and c["b"] == 1
    pp = c["per_phase"]
    m = granshock.compare(cont, md)
    assert m["E_nu"].dims == ("phase",)
    np.testing.assert_allclose(m["phase"].values, pp["phase"], rtol=0, atol=1e-12)
    for key in ("E_nu", "E_T"):
        want = np.array([math.nan if x is None else x for x in pp[key]], dtype=float)
        assert np.isfinite(want).all()
        np.testing.assert_allclose(m[key].values, want, rtol=0, atol=1e-12, err_msg=key)
    # Paths work as well as Datasets.
    m2 = granshock.compare(files["continuum"], files["md"])
    np.testing.assert_array_equal(m2["E_nu"].values, m["E_nu"].values)


def test_compare_refuses_different_grids(md, cont):
    with pytest.raises(ValueError, match="z grids"):
        granshock.compare(cont.isel(z=slice(0, 40)), md)
    with pytest.raises(ValueError, match="phase grids"):
        granshock.compare(cont.isel(phase=slice(0, 5)), md)
    with pytest.raises(ValueError, match="no T"):
        granshock.compare(cont.drop_vars("T"), md)


def test_refuses_non_profiles(tmp_path):
    text = tmp_path / "notes.h5"
    text.write_text("not hdf5\n")
    with pytest.raises(ValueError, match="not a granshock profile"):
        granshock.open_profile(text)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["phase"] = np.linspace(0, 0.9, 10)
        f["z"] = np.arange(5) + 0.5
    with pytest.raises(ValueError, match="not a granshock profile.*engine"):
        granshock.open_profile(other)
    with pytest.raises(ValueError):
        granshock.open_profile(tmp_path / "missing.h5")
