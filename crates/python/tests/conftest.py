"""Shared fixtures: the nimbus binary (NIMBUS, set by tests/python.rs) and scratch scenes."""

import os
import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]

# a gradient-shaded Maya fluid moving along +X from frame 1 to frame 6: a real sequence
ANIMATED_MA = """//Maya ASCII 2016 scene
requires maya "2016";
createNode transform -n "puff";
createNode fluidShape -n "puffShape" -p "puff";
\tsetAttr ".rw" 8;
\tsetAttr ".rh" 8;
\tsetAttr ".rd" 8;
\tsetAttr ".dw" 2;
\tsetAttr ".dh" 2;
\tsetAttr ".dd" 2;
\tsetAttr ".dmt" 0;
\tsetAttr ".vmt" 0;
\tsetAttr ".opi" 4;
\tsetAttr ".dos" 1;
createNode animCurveTL -n "puff_translateX";
\tsetAttr -s 2 ".ktv[0:1]"  1 -2 6 2;
connectAttr "puff_translateX.o" "puff.tx";
createNode transform -n "cam";
\tsetAttr ".t" -type "double3" 0 0 12 ;
createNode camera -n "camShape" -p "cam";
"""


@pytest.fixture
def nimbus_exe():
    exe = os.environ.get("NIMBUS")
    if not exe or not os.path.exists(exe):
        pytest.fail("NIMBUS must name the nimbus binary (tests/python.rs sets it)")
    return exe


@pytest.fixture
def animated(tmp_path):
    """A 6-frame Maya sequence scene, written to a scratch folder."""
    path = tmp_path / "anim.ma"
    path.write_text(ANIMATED_MA)
    return path


def blob(n=12, dtype=np.float32):
    """A soft ball of density in an n³ grid indexed [x, y, z], brighter toward +x."""
    x, y, z = np.meshgrid(*[np.linspace(-1, 1, n)] * 3, indexing="ij")
    d = np.clip(1.0 - np.sqrt(x * x + y * y + z * z), 0.0, 1.0) * (1.0 + 0.5 * x)
    return d.astype(dtype)
