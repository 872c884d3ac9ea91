"""The command line answers at once: parsing (and `--help`) loads neither torch nor the physics,
nor the plotting and statistics stacks; each subcommand loads what it needs after parsing. An
output it cannot write is one line of error, before any work."""

import subprocess
import sys

import pytest

from mlpcpg.cli import main

POLICY = "results/reference/walking/fixed-2hz-steer-seed0/policy.pt"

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
                                  ["video", "--help"], ["video-grid", "--help"],
                                  ["status", "--help"], ["export-policy", "--help"],
                                  ["train", "--config", "nope", "--steps", "1", "--out", "x"]])
def test_parsing_loads_no_heavy_module(argv):
    result = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv, heavy=HEAVY)],
                            capture_output=True, text=True, check=True)
    assert result.stdout.strip().splitlines()[-1] == "[]", result.stdout[-500:]


@pytest.mark.parametrize(("argv", "message"), [
    (["--batch-size", "0"], "sac.batch_size must be an integer >= 1, got 0"),
    (["--temporal-weight", "nan"], "sac.temporal_weight must be a finite number"),
    (["--seed", "1", "--seeds", "0", "1"], "pass --seed or --seeds, not both"),
])
def test_a_bad_training_setting_is_refused_before_torch_loads(argv, message, tmp_path):
    """The settings are checked before the trainer (torch, PyBullet) is imported, so a bad
    flag is answered at once, with the field and what it may be."""
    argv = ["train", "--config", "adaptive-curve", "--steps", "10", "--out", str(tmp_path / "r"),
            *argv]
    result = subprocess.run([sys.executable, "-c", PROBE.format(argv=argv, heavy=HEAVY)],
                            capture_output=True, text=True, check=True)
    assert message in result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[]", result.stdout[-500:]
    assert not (tmp_path / "r").exists()


def test_settings_modules_load_no_heavy_module():
    """What the pipeline imports at parse time (check_config, the registries) is as light."""
    modules = ("mlpcpg.settings.train_config", "mlpcpg.settings.evaluation_settings",
               "mlpcpg.settings.configurations",
               "mlpcpg.figures.catalog", "mlpcpg.settings.video_settings",
               "mlpcpg.evaluation.columns", "mlpcpg.seeds")
    probe = (f"import sys, importlib\nfor m in {modules!r}: importlib.import_module(m)\n"
             f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize("argv", [
    ["walk-check", "--checkpoint", POLICY, "--episodes", "1", "--out", "{blocked}/check.json"],
    ["evaluate", "--checkpoint", POLICY, "--out", "{blocked}/eval"],
    ["snapshots", "--checkpoint", POLICY, "--out", "{blocked}/snapshots"],
    ["video", "--checkpoint", POLICY, "--out", "{blocked}/videos"],
    ["video-grid", "--checkpoints", POLICY, "--out", "{blocked}/grid.gif"],
    ["figures", "--only", "2", "--out", "{blocked}/figures"],
    ["train", "--config", "adaptive-curve", "--steps", "10", "--out", "{blocked}/run"],
])
def test_an_output_under_a_file_is_one_line_of_error(argv, tmp_path, capsys):
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    assert main([a.format(blocked=blocked) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"mlpcpg {argv[0]}: error:") and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
