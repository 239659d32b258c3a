"""calibrate's flags refuse hostile values in one line naming the flag (exit 2)."""
import pytest

from atom_rviz_calibration.cli import flags


def refused(capsys, argv):
    with pytest.raises(SystemExit) as exit_:
        flags.parse_args(argv)
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and len(err.splitlines()) == 1, err
    return err


@pytest.mark.parametrize("argv, flag", [
    (["-mi", "1" * 400], None), (["-ss", "9" * 5000], "-ss (--sample_seed)"), (["-sr", "1e400"], "-sr"),
    (["-rf", "r\x00.json"], "-rf (--results_file)"), (["-pattern", "p\x00"], "-pattern"),
    (["-csf", "0-3\x00"], "-csf")])
def test_huge_numbers_and_nul_characters(capsys, argv, flag):
    if flag is None:  # a 400-digit integer is an integer >= 1: accepted as such, never a traceback
        assert flags.parse_args(["-json", "d.json", *argv]).max_iterations == int("1" * 400)
        return
    err = refused(capsys, ["-json", "d.json", *argv])
    assert err.startswith(f"calibrate: {flag}") and len(err) < 300, err


@pytest.mark.parametrize("flag", ["-rf", "-ox", "-oj"])
def test_no_output_may_overwrite_the_input_dataset(capsys, tmp_path, flag):
    path = tmp_path / "dataset.json"
    path.write_text("{}")
    err = refused(capsys, ["-json", str(path), flag, str(tmp_path / "." / "dataset.json")])
    assert "is the input -json (--json_file)" in err
