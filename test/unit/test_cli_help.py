"""Every command's -h prints its usage and exits 0 (argparse help strings are %-formatted, so a
bare '%' in one crashes -h)."""
import importlib

import pytest

COMMANDS = ["atom_rviz_calibration.cli.calibrate", "atom_rviz_calibration.cli.evaluate",
            "atom_rviz_calibration.demo.maker"]


@pytest.mark.parametrize("module", COMMANDS)
def test_help_exits_cleanly(module, capsys):
    main = importlib.import_module(module).main
    with pytest.raises(SystemExit) as exc:
        main(["-h"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage:") and len(out.splitlines()) > 3
