"""A function run in a fresh Python process, for what is per process (precision, threads, the
kernels' compilation): the parent calls :func:`launch` with the command of a script and the
function's arguments; the script, given ``--worker JSON``, calls :func:`answer`, which prints the
function's result as JSON on its last line of output. Imports nothing of the package.
"""
from __future__ import annotations

import json
import subprocess
from typing import Any, Callable, Mapping, Sequence


class WorkerFailed(RuntimeError):
    """The worker process exited with an error; the message is the last line of its stderr
    (the exception's own line)."""


def launch(command: Sequence[str], arguments: Sequence[Any],
           env: Mapping[str, str] | None = None) -> Any:
    """Run ``command --worker JSON(arguments)`` and return the JSON its last output line holds;
    raise WorkerFailed if it exits with an error."""
    proc = subprocess.run([*command, "--worker", json.dumps(list(arguments))], capture_output=True,
                          text=True, env=None if env is None else dict(env))
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines()
        raise WorkerFailed(lines[-1] if lines else f"exit {proc.returncode}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def answer(function: Callable[..., Any], arguments: str) -> None:
    """The worker's side: call ``function`` with the ``--worker`` JSON list and print the result
    as JSON."""
    print(json.dumps(function(*json.loads(arguments))))
