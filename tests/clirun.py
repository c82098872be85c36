"""Running the `taichi-adhesion` command line in a subprocess (its environment: the `env` fixture of
conftest.py, with its own slab cache), or in this process for the reading commands."""
import subprocess
import sys


def cli(env, *args, timeout=600):
    return subprocess.run([sys.executable, "-m", "taichi_adhesion.cli", *args], env=env,
                          capture_output=True, text=True, timeout=timeout)


def cli_here(capsys, *args) -> subprocess.CompletedProcess:
    """``taichi-adhesion ARGS`` as ``cli.main(ARGS)`` in this process, its exit status and
    output as ``cli``'s: for the reading commands (info, export, repair), which import no Taichi
    (test_cli's `test_reading_commands_do_not_import_taichi…` holds that), without the ~1.5 s
    of a fresh interpreter's start."""
    from taichi_adhesion.cli import main

    capsys.readouterr()
    try:
        code = main(list(args))
    except SystemExit as e:  # argparse's refusals
        code = e.code
    out = capsys.readouterr()
    return subprocess.CompletedProcess(["taichi-adhesion", *args], code, out.out, out.err)
