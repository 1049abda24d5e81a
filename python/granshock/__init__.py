"""Read granshock profile files (HDF5) into xarray, and compare two of them.

The layout read here is the one in docs/manual.md, "Profile files (HDF5)". Only h5py, numpy and xarray
are needed (no netCDF engine): the file is read with h5py and the Dataset is built in memory.

    import granshock
    md = granshock.open_profile("md.h5")
    c = granshock.open_profile("continuum.h5")
    m = granshock.compare(c, md)      # per-phase E_nu, E_T, as `granshock compare` computes them
    s = granshock.open_series("md.h5")  # the MD's per-cycle series, dims (replica, cycle)

Conventions of the Dataset that open_profile returns (see python/README.md):

- dimensions ``phase``, ``z`` and, for the plate-pressure series, ``phase_fine``; ``bnds`` (size 2) for
  the bin bounds ``z_bounds`` and ``phase_fine_bounds`` (CF: ``z.attrs["bounds"] == "z_bounds"``), read
  from the file; a file of an older granshock has none and ``z_bounds`` is computed from the centres;
- every dataset of the file is a data variable with its ``units`` and ``long_name``; a field ``X`` that
  has a standard error ``X_err`` carries ``ancillary_variables = "X_err"`` (CF);
- empty MD bins: in an MD profile, where the centre count ``nu`` is 0 no grain was seen and the file
  holds T = w = Theta = 0 (and errors 0). open_profile replaces those by NaN in T, w, Theta and their
  ``_err`` (``mask_empty=False`` keeps the stored zeros). nu, nu_vol and their errors are never masked
  (nu_vol can be above zero in a bin with no centre: a sphere reaches into it). Continuum profiles are
  not masked;
- Dataset attributes: the root attributes (``engine``, ``scene``, ``scene_source``,
  ``granshock_version`` and, in newer files, ``Conventions`` and ``reduced_units``) as they are, and every attribute of ``/stats`` flattened with the prefix
  ``stats_`` (``ds.attrs["stats_wall_seconds"]``; flat, so that ``ds.to_netcdf`` can write them).
  ``stats(ds)`` gives them back as a dict without the prefix.

The MD's per-cycle time series (the file's group /series) are a Dataset of their own, from open_series:
one data variable per series with dims ``(replica, cycle)``, coordinates ``replica`` (0..K-1) and
``cycle`` (the run's cycles, transient ones included), the attribute ``first_averaged_cycle`` and a
boolean coordinate ``averaged`` on ``cycle``. open_profile leaves them out (they are not on its grids).
"""

from __future__ import annotations

import os

import h5py
import numpy as np
import xarray as xr

__all__ = ["open_profile", "open_series", "compare", "stats", "ProfileError", "__version__"]
__version__ = "0.1.0"

# The dimension scales of a profile file, in the order they are looked for.
_SCALES = ("phase", "z", "phase_fine")
_ROOT_ATTRS = ("engine", "scene", "scene_source", "granshock_version")
# Root attributes of newer files (docs/manual.md): kept when present, absent from older files.
_OPTIONAL_ROOT_ATTRS = ("Conventions", "reduced_units")
# The scales whose bins have edges, and the dataset that holds them ([n, 2], CF bounds); /phase has none
# (its phases are instants). Older files have no bounds: z's are then computed from the centres.
_BOUNDS = {"z": "z_bounds", "phase_fine": "phase_fine_bounds"}
_ENGINES = ("md", "continuum")
# Fields that are means over the grains whose centres are in a bin: undefined where there are none.
_MASKED = ("T", "w", "Theta")
STATS_PREFIX = "stats_"


class ProfileError(ValueError):
    """A file that is not a (readable) granshock profile file."""


def _text(v):
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.ndarray) and v.dtype.kind in "SO" and v.shape == ():
        return _text(v[()])
    return v


def _attr(v):
    """An HDF5 attribute value as a plain Python/numpy value."""
    v = _text(v)
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
    if isinstance(v, np.generic):
        v = v.item()
    return v


def _dims_of(name, ds, sizes):
    """The dimension names of dataset ds: from its attached dimension scales, else by its shape."""
    dims = []
    try:
        for i, d in enumerate(ds.dims):
            if len(d) == 0:
                break
            scale = d[0].name.lstrip("/")
            if scale not in sizes or sizes[scale] != ds.shape[i]:
                break
            dims.append(scale)
    except Exception:  # dangling or foreign dimension lists: fall back to the shapes
        dims = []
    if len(dims) == ds.ndim:
        return tuple(dims)
    # By shape: [P, Z] fields, [P] and [F] series.
    P, Z, F = sizes.get("phase"), sizes.get("z"), sizes.get("phase_fine")
    if ds.ndim == 2 and ds.shape == (P, Z):
        return ("phase", "z")
    if ds.ndim == 1 and ds.shape[0] == P and P != F:
        return ("phase",)
    if ds.ndim == 1 and F is not None and ds.shape[0] == F and P != F:
        return ("phase_fine",)
    raise ProfileError(f"/{name}: shape {ds.shape} fits none of [phase, z], [phase], [phase_fine]")


def _z_bounds(z):
    """Bin edges [z - dz/2, z + dz/2]: halfway between neighbouring centres, the outer halves mirrored
    (for the uniform bins the engines write, exactly z -/+ bin_width / 2)."""
    z = np.asarray(z, dtype=float)
    if z.size == 1:
        return np.array([[z[0] - 0.5, z[0] + 0.5]])
    mid = 0.5 * (z[1:] + z[:-1])
    lower = np.concatenate([[z[0] - (mid[0] - z[0])], mid])
    upper = np.concatenate([mid, [z[-1] + (z[-1] - mid[-1])]])
    return np.stack([lower, upper], axis=1)


def open_profile(path, mask_empty=True) -> xr.Dataset:
    """Read a granshock profile file into an xarray.Dataset (see the module docstring for the layout).

    Raises ValueError (ProfileError) for a file that is not an HDF5 granshock profile."""
    path = os.fspath(path)
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as e:
        raise ProfileError(f"{path}: not a granshock profile file (not a readable HDF5 file: {e})") from None
    with f:
        missing = [a for a in _ROOT_ATTRS if a not in f.attrs]
        engine = _attr(f.attrs["engine"]) if "engine" in f.attrs else None
        if missing or engine not in _ENGINES:
            why = f"missing root attribute(s) {', '.join(missing)}" if missing else f"engine {engine!r}"
            raise ProfileError(f"{path}: not a granshock profile file ({why})")
        for s in ("phase", "z"):
            if s not in f or not isinstance(f.get(s, getlink=False), h5py.Dataset):
                raise ProfileError(f"{path}: not a granshock profile file (no dataset /{s})")
        if "stats" in f and not isinstance(f["stats"], h5py.Group):
            raise ProfileError(f"{path}: damaged profile file (/stats is not a group)")

        sizes = {}
        coords = {}
        for s in _SCALES:
            if s not in f:
                continue
            d = f[s]
            if not isinstance(d, h5py.Dataset) or d.ndim != 1:
                raise ProfileError(f"{path}: damaged profile file (/{s} is not a 1-d dataset)")
            sizes[s] = d.shape[0]
            coords[s] = xr.Variable((s,), d[()].astype(float), attrs=_var_attrs(d))

        data = {}
        for name, obj in f.items():
            if name in _SCALES or name in _BOUNDS.values() or name == "stats":
                continue
            if not isinstance(obj, h5py.Dataset):
                continue  # not part of the layout; ignored
            try:
                values = obj[()]
            except Exception as e:
                raise ProfileError(f"{path}: damaged profile file (/{name}: {e})") from None
            dims = _dims_of(name, obj, sizes)
            data[name] = xr.Variable(dims, np.asarray(values, dtype=float), attrs=_var_attrs(obj))

        attrs = {a: _attr(f.attrs[a]) for a in _ROOT_ATTRS + _OPTIONAL_ROOT_ATTRS if a in f.attrs}
        bounds = {}
        for scale, bname in _BOUNDS.items():
            if bname not in f or scale not in sizes:
                continue
            b = f[bname]
            if not isinstance(b, h5py.Dataset) or b.shape != (sizes[scale], 2):
                raise ProfileError(f"{path}: damaged profile file (/{bname} is not [{scale}={sizes[scale]}, 2])")
            bounds[scale] = xr.Variable((scale, "bnds"), b[()].astype(float), attrs=_var_attrs(b))
        if "stats" in f:
            for k, v in f["stats"].attrs.items():
                attrs[STATS_PREFIX + k] = _attr(v)

    for name, var in data.items():
        if name + "_err" in data:
            var.attrs["ancillary_variables"] = name + "_err"

    if "z" in coords and "z" not in bounds:  # an older file: the edges halfway between centres
        bounds["z"] = xr.Variable(
            ("z", "bnds"), _z_bounds(coords["z"].values),
            attrs={"units": coords["z"].attrs.get("units", ""), "long_name": "bounds of the z bins"})
    for scale, b in bounds.items():
        coords[scale].attrs["bounds"] = _BOUNDS[scale]
        data[_BOUNDS[scale]] = b

    if mask_empty and engine == "md" and "nu" in data:
        empty = data["nu"].values == 0
        for base in _MASKED:
            for name in (base, base + "_err"):
                if name in data and data[name].dims == ("phase", "z"):
                    v = data[name].values.copy()
                    v[empty] = np.nan
                    data[name] = xr.Variable(data[name].dims, v, attrs=data[name].attrs)
                    data[name].attrs["comment"] = "NaN in the empty bins (nu == 0: no grain centre was seen)"

    ds = xr.Dataset(data_vars=data, coords=coords, attrs=attrs)
    ds.attrs["source_file"] = path
    return ds


def open_series(path) -> xr.Dataset:
    """The per-cycle time series of an MD profile file (group /series) as an xarray.Dataset with dims
    (replica, cycle); see the module docstring. A profile without series (a continuum profile, or an MD
    file of an older granshock) gives an empty Dataset. Raises ProfileError for a file that is not a
    profile file or whose /series is damaged (a series not [replica, cycle], no /series/cycle)."""
    open_profile(path)  # the same checks of the file as a whole
    path = os.fspath(path)
    with h5py.File(path, "r") as f:
        if "series" not in f:
            return xr.Dataset(attrs={"source_file": path})
        g = f["series"]
        if not isinstance(g, h5py.Group):
            raise ProfileError(f"{path}: damaged profile file (/series is not a group)")
        if "cycle" not in g or not isinstance(g["cycle"], h5py.Dataset) or g["cycle"].ndim != 1:
            raise ProfileError(f"{path}: damaged profile file (no 1-d /series/cycle scale)")
        if "first_averaged_cycle" not in g.attrs:
            raise ProfileError(f"{path}: damaged profile file (/series has no first_averaged_cycle)")
        cycle = g["cycle"][()].astype(float)
        first = int(_attr(g.attrs["first_averaged_cycle"]))
        data = {}
        K = None
        for name, obj in g.items():
            if name == "cycle" or not isinstance(obj, h5py.Dataset):
                continue
            if obj.ndim != 2 or obj.shape[1] != cycle.size or (K is not None and obj.shape[0] != K):
                raise ProfileError(f"{path}: damaged profile file (/series/{name} has shape {obj.shape}, "
                                   f"expected [replica, cycle={cycle.size}])")
            K = obj.shape[0]
            data[name] = xr.Variable(("replica", "cycle"), np.asarray(obj[()], dtype=float), attrs=_var_attrs(obj))
        coords = {"cycle": xr.Variable(("cycle",), cycle, attrs=_var_attrs(g["cycle"])),
                  "replica": np.arange(K or 0),
                  "averaged": xr.Variable(("cycle",), cycle >= first,
                                          attrs={"long_name": "cycle is one of the averaged ones"})}
    return xr.Dataset(data_vars=data, coords=coords,
                      attrs={"first_averaged_cycle": first, "source_file": path})


def _var_attrs(d):
    out = {}
    for k in ("units", "long_name"):
        if k in d.attrs:
            out[k] = _attr(d.attrs[k])
    return out


def stats(ds: xr.Dataset) -> dict:
    """The /stats attributes of a Dataset from open_profile, without the ``stats_`` prefix."""
    n = len(STATS_PREFIX)
    return {k[n:]: v for k, v in ds.attrs.items() if k.startswith(STATS_PREFIX)}


def _as_dataset(x):
    return x if isinstance(x, xr.Dataset) else open_profile(x)


def _same_grid(a, b):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= 1e-12 * (1.0 + np.abs(b))))


def _unmasked(ds, name):
    """A field as the file stores it: the NaN open_profile puts into empty MD bins back to 0."""
    v = ds[name].values.astype(float)
    if ds.attrs.get("engine") == "md" and "nu" in ds:
        v = np.where(np.isnan(v) & (ds["nu"].values == 0), 0.0, v)
    return v


def compare(a, b, T_nu_min=0.01) -> xr.Dataset:
    """Per-phase E_nu and E_T of profile a (under test) against b (the reference; the MD, when one is),
    as `granshock compare` computes them (docs/physics.md section 6):

        E_nu = int |nu_A - nu_B| dz / int nu_B dz        (an MD profile's nu_vol in place of its nu)
        E_T  = int nu_B |T_A - T_B| dz / int nu_B T_B dz  (nu_B: b's centre count nu; bins nu_B >= T_nu_min)

    as midpoint sums over b's bins; bins where a needed value is not finite drop out (the NaN of empty MD
    bins is read as the stored 0, as granshock does). a and b are Datasets from open_profile or paths.
    Only profiles on the same phase and z grids are compared (granshock itself would resample): anything
    else is a ValueError. Returns a Dataset with E_nu and E_T on b's phases."""
    a = _as_dataset(a)
    b = _as_dataset(b)
    for who, p in (("a", a), ("b", b)):
        for need in ("nu", "T"):
            if need not in p:
                raise ValueError(f"compare: profile {who} has no {need}")
    for dim in ("phase", "z"):
        if not _same_grid(a[dim].values, b[dim].values):
            raise ValueError(f"compare: the profiles have different {dim} grids "
                             f"({a.sizes[dim]} and {b.sizes[dim]} points); only the same grids are compared")

    def material(p):
        return ("nu_vol" if "nu_vol" in p else "nu")

    nu_a = a[material(a)].values.astype(float)
    nu_b = b[material(b)].values.astype(float)
    T_a = _unmasked(a, "T")
    T_b = _unmasked(b, "T")
    w_b = b["nu"].values.astype(float)

    z = b["z"].values.astype(float)
    Z = z.size
    if Z > 1:
        half = 0.5 * np.diff(z)
        left = np.concatenate([[half[0]], half])
        right = np.concatenate([half, [left[-1]]])
        dz = left + right
    else:
        dz = np.ones(1)

    ok_nu = np.isfinite(nu_a) & np.isfinite(nu_b)
    num_nu = np.where(ok_nu, np.abs(nu_a - nu_b), 0.0) @ dz
    den_nu = np.where(ok_nu, nu_b, 0.0) @ dz
    layer = np.isfinite(w_b) & (w_b > 0) & (w_b >= T_nu_min)
    ok_T = layer & np.isfinite(T_a) & np.isfinite(T_b)
    num_T = np.where(ok_T, w_b * np.abs(T_a - T_b), 0.0) @ dz
    den_T = np.where(ok_T, w_b * T_b, 0.0) @ dz
    with np.errstate(divide="ignore", invalid="ignore"):
        E_nu = np.where(den_nu > 0, num_nu / np.where(den_nu > 0, den_nu, 1.0), np.nan)
        E_T = np.where(den_T > 0, num_T / np.where(den_T > 0, den_T, 1.0), np.nan)

    phase = xr.Variable(("phase",), b["phase"].values, attrs=dict(b["phase"].attrs))
    return xr.Dataset(
        data_vars={
            "E_nu": (("phase",), E_nu, {"units": "1", "long_name": "integrated relative error of nu, "
                                        "int |nu_A - nu_B| dz / int nu_B dz"}),
            "E_T": (("phase",), E_T, {"units": "1", "long_name": "nu_B-weighted relative error of T, "
                                      "int nu_B |T_A - T_B| dz / int nu_B T_B dz"}),
        },
        coords={"phase": phase},
        attrs={"nu_a": material(a), "nu_b": material(b), "T_nu_min": float(T_nu_min),
               "engine_a": a.attrs.get("engine", ""), "engine_b": b.attrs.get("engine", "")},
    )
