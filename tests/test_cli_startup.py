"""The command line answers at once: parsing (and `--help`) loads neither torch nor the physics,
nor the plotting and statistics stacks; each subcommand loads what it needs after parsing."""

import subprocess
import sys

import pytest

HEAVY = ("torch", "pybullet", "scipy", "pandas", "matplotlib")
PROBE = """
import sys
from mlpcpg.cli import main
try:
    main({argv!r})
except SystemExit:
    pass
print(sorted(m for m in {heavy!r} if m in sys.modules))
"""


@pytest.mark.parametrize("argv", [["--help"], ["train", "--help"], ["walk-check", "--help"],
                                  ["evaluate", "--help"], ["aggregate", "--help"],
                                  ["figures", "--help"], ["snapshots", "--help"],
                                  ["status", "--help"], ["export-policy", "--help"],
                                  ["train", "--config", "nope", "--steps", "1", "--out", "x"]])
def test_parsing_loads_no_heavy_module(argv):
    result = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv, heavy=HEAVY)],
                            capture_output=True, text=True, check=True)
    assert result.stdout.strip().splitlines()[-1] == "[]", result.stdout[-500:]


def test_settings_modules_load_no_heavy_module():
    """What the pipeline imports at parse time (check_config, the registries) is as light."""
    modules = ("mlpcpg.train_config", "mlpcpg.evaluation.settings", "mlpcpg.configurations",
               "mlpcpg.figures.catalog", "mlpcpg.evaluation.schema", "mlpcpg.seeds")
    probe = (f"import sys, importlib\nfor m in {modules!r}: importlib.import_module(m)\n"
             f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "[]"
