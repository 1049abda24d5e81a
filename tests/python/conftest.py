"""Shared by the tests of python/granshock: the granshock binary ($GRANSHOCK_BINARY, default
build/cli/granshock under the repository root; the tests skip only if it does not exist) and the small
MD and continuum profiles it makes once per session."""
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("GRANSHOCK_BINARY", REPO / "build" / "cli" / "granshock"))
SMALL = ["--set", "sampling.phases=10", "--set", "sampling.bin_width=1.0",
         "--set", "sampling.transient_cycles=2", "--set", "sampling.cycles=3"]


def run(*args):
    if not BINARY.is_file():
        pytest.skip(f"granshock binary not found: {BINARY} (set GRANSHOCK_BINARY)")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    r = subprocess.run([str(BINARY), *map(str, args)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{args}: exit {r.returncode}\n{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="session")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("profiles")
    out = {"md": d / "md.h5", "continuum": d / "continuum.h5", "md_frictional": d / "md_frictional.h5"}
    run("md", "shock-frictionless", "-q", "-o", out["md"], *SMALL, "--set", "md.blocks=3")
    run("continuum", "shock-frictionless", "-q", "-o", out["continuum"], *SMALL, "--set", "continuum.cells=100")
    run("md", "shock-frictional", "-q", "-o", out["md_frictional"], *SMALL, "--set", "md.blocks=3")
    return out
