"""Every units attribute of a real MD and continuum profile parses in the file's unit grammar
(docs/manual.md, "Units"): "1", or space-separated factors SYMBOL or SYMBOL^N (N a nonzero integer) over
the symbols the root attribute reduced_units defines. pint is not part of the test environment, so the
grammar is checked by the small parser here, which also gives each unit's exponents: the dimensions of
every quantity are checked against docs/physics.md section 1."""
import re

import h5py
import pytest



FACTOR = re.compile(r"^([A-Za-z_]+)(?:\^(-?[1-9][0-9]*))?$")

# Exponents of (sigma, m, tau) per quantity, from docs/physics.md section 1: speeds sqrt(g sigma),
# temperatures g sigma, pressures m g / sigma^2, energies per area m g / sigma; g = sigma tau^-2.
LENGTH, SPEED, TEMPERATURE = {"sigma": 1}, {"sigma": 1, "tau": -1}, {"sigma": 2, "tau": -2}
EXPECTED = {
    "phase": {}, "phase_fine": {}, "phase_fine_bounds": {}, "z": LENGTH, "z_bounds": LENGTH,
    "nu": {}, "nu_vol": {}, "T": TEMPERATURE, "Theta": TEMPERATURE, "w": SPEED, "z_cm": LENGTH,
    "plate_pressure": {"m": 1, "sigma": -1, "tau": -2},
    "kinetic_energy": {"m": 1, "tau": -2}, "rotational_energy": {"m": 1, "tau": -2},
    "series/cycle": {}, "series/collisions_gg": {}, "series/collisions_gp": {}, "series/collisions_gw": {},
    "series/slab_fraction_max": {}, "series/z_cm": LENGTH,
    "series/plate_impulse": {"m": 1, "sigma": 1, "tau": -1},
    "series/kinetic_energy": {"m": 1, "sigma": 2, "tau": -2}, "series/rotational_energy": {"m": 1, "sigma": 2, "tau": -2},
}


def symbols(reduced_units):
    """The symbols reduced_units defines: 'SYMBOL: meaning; ...'."""
    out = set()
    for entry in reduced_units.split(";"):
        name, sep, meaning = entry.partition(":")
        assert sep and meaning.strip() and FACTOR.match(name.strip()), f"reduced_units entry {entry!r}"
        out.add(name.strip())
    return out


def parse(unit, known):
    """The exponents of a unit string in the grammar; AssertionError naming the fault otherwise."""
    if unit == "1":
        return {}
    exps = {}
    assert unit == unit.strip() and "  " not in unit, f"unit {unit!r}: factors are separated by one space"
    for factor in unit.split(" "):
        m = FACTOR.match(factor)
        assert m, f"unit {unit!r}: factor {factor!r} is not SYMBOL or SYMBOL^N"
        sym, n = m.group(1), int(m.group(2) or 1)
        assert sym in known, f"unit {unit!r}: symbol {sym!r} is not defined in reduced_units {sorted(known)}"
        assert sym not in exps, f"unit {unit!r}: symbol {sym!r} appears twice"
        exps[sym] = n
    return exps


def test_parser_refuses_the_older_spellings():
    known = {"sigma", "m", "tau"}
    for bad in ("g sigma", "sqrt(g sigma)", "m g / sigma^2", "sigma^0.5", "sigma  tau", "sigma^ 2", ""):
        with pytest.raises(AssertionError):
            parse(bad, known)
    assert parse("m sigma^-1 tau^-2", known) == {"m": 1, "sigma": -1, "tau": -2}


@pytest.mark.parametrize("which", ["md", "continuum", "md_frictional"])
def test_every_units_attribute_parses(files, which):
    with h5py.File(files[which], "r") as f:
        known = symbols(f.attrs["reduced_units"])
        assert known == {"sigma", "m", "tau"}
        seen = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                assert "units" in obj.attrs, f"/{name} has no units"
                base = name[:-4] if name.endswith("_err") else name
                assert base in EXPECTED, f"/{name}: no expected dimensions in this test (add them)"
                assert parse(obj.attrs["units"], known) == EXPECTED[base], f"/{name}: {obj.attrs['units']!r}"
                seen.append(name)

        f.visititems(visit)
    assert {"z", "z_bounds", "T", "w", "plate_pressure", "kinetic_energy"} <= set(seen)
    if which.startswith("md"):
        assert {"T_err", "series/plate_impulse", "series/kinetic_energy"} <= set(seen)
