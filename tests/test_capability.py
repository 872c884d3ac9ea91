"""The capability ladder that .ci/run's second pass of the numerics tests uses."""

import os
import subprocess
import sys

import pytest

from mlpcpg.capability import main, narrower


@pytest.mark.parametrize(("capability", "expected"), [
    ("AVX512", "avx2"), ("avx2", "default"), ("default", "default"), ("VSX", "default")])
def test_narrower_steps_down_one_rung(capability, expected):
    assert narrower(capability) == expected


def test_the_narrower_cap_is_the_one_torch_then_runs(tmp_path):
    """Capped with ATEN_CPU_CAPABILITY, torch reports the narrower capability (so the second
    pass really runs other kernels, unless the machine is at 'default' already)."""
    cap = subprocess.run([sys.executable, "-m", "mlpcpg.capability", "narrower"],
                         capture_output=True, text=True, check=True).stdout.strip()
    env = {**os.environ, "ATEN_CPU_CAPABILITY": cap}
    ran = subprocess.run([sys.executable, "-m", "mlpcpg.capability", "current"], env=env,
                         capture_output=True, text=True, check=True).stdout.strip()
    assert ran == cap


def test_usage_is_refused_with_a_message(capsys):
    assert main(["widest"]) == 2
    assert "current|narrower" in capsys.readouterr().err
