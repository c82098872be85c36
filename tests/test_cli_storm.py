"""The kill storm's program (cli/storm.py) and its hook's arguments (simulate/killstorm.py):
what ``run_segment`` passes is read back; anything else is a one-line usage error."""
import pytest

from taichi_adhesion.cli import storm
from taichi_adhesion.simulate.killstorm import HOOK_PROGRAM, hook_arguments


def test_the_hook_program_is_this_module():
    assert HOOK_PROGRAM == storm.__name__


def test_hook_arguments_read_what_run_segment_passes():
    assert hook_arguments(["7", "-1.0", "0.0", "run", "--resume", "a.h5"]) == \
        (7, -1.0, 0.0, ["run", "--resume", "a.h5"])
    assert hook_arguments(["3", "2.5", "0.999"]) == (3, 2.5, 0.999, [])


@pytest.mark.parametrize("argv, named", [
    (["7", "-1.0"], "expected FD ARM POINT"),
    (["seven", "-1.0", "0.5", "run"], "'seven -1.0 0.5'"),
    (["7", "-0.5", "0.5", "run"], "-0.5"),  # a delay is >= 0, or -1 for none
    (["7", "1.0", "1.0", "run"], "POINT in [0, 1)"),
    (["-2", "1.0", "0.5", "run"], "FD >= 0"),
])
def test_bad_hook_arguments_name_the_bad_value_and_what_is_allowed(argv, named):
    with pytest.raises(ValueError, match="FD ARM POINT") as raised:
        hook_arguments(argv)
    assert named in str(raised.value)


def test_the_program_answers_bad_arguments_with_a_usage_error(capsys):
    assert storm.main(["7", "x", "0.5", "run"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("taichi_adhesion.cli.storm: FD ARM POINT = '7 x 0.5'") and \
        err.count("\n") == 1
