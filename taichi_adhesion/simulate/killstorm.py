"""A kill storm (issue 36, item 3): a run killed with SIGKILL at many random moments, some of
them inside checkpoint writes, resumed each time with ``taichi-adhesion run --resume`` until it
completes, and its final file compared bitwise with the uninterrupted run's.

How it runs. Every run is a subprocess of the command line under a *hook*, :func:`hooked`,
started as the cli's program :data:`HOOK_PROGRAM` (``python -m taichi_adhesion.cli.storm FD
ARM POINT ARGS...``: the cli imports this layer, never the reverse), which wraps
``RunWriter.write_checkpoint`` and then hands ``ARGS`` to the CLI's ``main``. The hook
reports on the pipe ``FD`` when each checkpoint write begins and ends (``begin STEP PATH``,
``end STEP``), and changes nothing that reaches the file. The uninterrupted reference run
is one of these, never killed; its stepping rate times the kills.

The moments. N moments are drawn uniformly over the run's steps (0, S) with a seeded
``numpy`` Generator and sorted; the reference's stepping rate (S over the time from the
beginning of its first checkpoint write, at step 0, to the end of its last, at step S) turns
each into a delay: the i-th kill comes when the run, started or resumed at checkpoint step c,
is expected to be at the i-th moment, (moment - c) / rate after its segment's first
checkpoint write (a fresh run's step 0, a resume's copy of its checkpoint), or at once if the
kills before have already thrown it back behind that moment. So the kills are spread over the
run's expected duration, none is lost to the interpreter's and Taichi's start, and each
lands before the run's end (a resumed process steps slower at first, so a kill tends to
come earlier in the run than its moment). A *timed* kill is the parent's SIGKILL once its
delay has passed, wherever the run is (inside a record, a checkpoint write, a resume's copy);
the hook's reports tell whether it landed inside a checkpoint write, and whether that was the
resume's copy's (the first write of a process whose writer is on the ``.resuming`` scratch:
a resume's writer keeps that name after it renames the copy over the file).

Forced checkpoint-write kills. A checkpoint is written in place into the slot not in use, in
n + 3 dataset writes (n arrays, ``slot_step``, ``slot_crc32``, a flush, then ``current``, the
pointer that makes it the committed one, and a flush; io/writer.py ``_Checkpoints.write``).
A forced kill arms the hook with its delay and a point p in 0..n + 3 (drawn uniformly): the
first checkpoint write that begins after the delay stops when p of its dataset writes are
done (p = 0: nothing written; 0 < p < n: part of the slot; p = n + 2: the slot written and
flushed, the pointer not yet written; p = n + 3: the pointer written, not flushed), says
``pause STEP P`` on the pipe and waits; the parent SIGKILLs it there. Polling the file from
outside cannot aim at a write of a few milliseconds; stopping inside it hits it every time,
at a point that is known.

After each kill the file must be readable and hold a committed checkpoint, or the run is
started anew when it had none yet (a fresh run killed before its step-0 checkpoint); then
``run --resume``. A segment that completes before its kill ends the storm early (its kill
did not land). The final file is compared with the reference by :func:`compare_files`.
"""
from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import h5py
import numpy as np

from ..io.layout import PROVENANCE
from ..io.reader import open_file, open_run, read_checkpoint

CHECKPOINT_GROUP = "/taichi_adhesion/checkpoint"

IGNORED = frozenset(PROVENANCE)
"""Attributes (``object@name``) two runs of the same inputs legitimately differ in: the
provenance (io/layout.py's PROVENANCE says why each)."""

HOOK_PROGRAM = "taichi_adhesion.cli.storm"
"""The module run as ``python -m`` for each of the storm's runs: :func:`hooked` around the CLI."""

_COPY = ".resuming"  # the suffix of a resume's copy of the file (simulate.driver.resume)
_PAUSE_S = 300.0  # a stopped child that no one kills ends itself after this long


# ------------------------------------------------------------------------------ comparison


def compare_files(path: str | os.PathLike, ref: str | os.PathLike) -> list[str]:
    """The differences between two run files, bitwise ([] when none): every object in both,
    every dataset of the same dtype, shape and bytes, every attribute equal (bytes for
    arrays) but the provenance of :data:`IGNORED`; and the final state, the committed
    checkpoint (step and arrays, bitwise). The checkpoint group's slots are compared through
    it alone: a resumed run may hold its last checkpoints in the other slots."""
    out: list[str] = []
    with open_file(os.fspath(path)) as a, open_file(os.fspath(ref)) as b:
        objects_a, objects_b = _objects(a), _objects(b)
        for name in sorted(objects_a.keys() ^ objects_b.keys()):
            out.append(f"{name}: only in {'the first' if name in objects_a else 'the second'} file")
        for name in sorted(objects_a.keys() & objects_b.keys()):
            oa, ob = objects_a[name], objects_b[name]
            if isinstance(oa, h5py.Dataset) != isinstance(ob, h5py.Dataset):
                out.append(f"{name}: a dataset in one file, a group in the other")
                continue
            if isinstance(oa, h5py.Dataset) and not name.startswith(CHECKPOINT_GROUP + "/"):
                why = _unequal(oa[()], ob[()])
                if why:
                    out.append(f"{name}: {why}")
            for key in sorted(set(oa.attrs) | set(ob.attrs)):
                if f"{name}@{key}" in IGNORED:
                    continue
                if key not in oa.attrs or key not in ob.attrs:
                    out.append(f"{name}@{key}: in one file only")
                elif why := _unequal(oa.attrs[key], ob.attrs[key]):
                    out.append(f"{name}@{key}: {why}")
    final_a, final_b = read_checkpoint(path), read_checkpoint(ref)
    if (final_a is None) != (final_b is None):
        out.append(f"{CHECKPOINT_GROUP}: a checkpoint in one file only")
    elif final_a is not None:
        (step_a, arrays_a), (step_b, arrays_b) = final_a, final_b
        if step_a != step_b:
            out.append(f"{CHECKPOINT_GROUP}: the final checkpoint is at step {step_a}, "
                       f"not {step_b}")
        for key in sorted(arrays_a.keys() | arrays_b.keys()):
            why = "in one file only" if key not in arrays_a or key not in arrays_b \
                else _unequal(arrays_a[key], arrays_b[key])
            if why:
                out.append(f"{CHECKPOINT_GROUP} (final state) {key}: {why}")
    return out


def _objects(f: h5py.File) -> dict[str, h5py.Group | h5py.Dataset]:
    found: dict[str, h5py.Group | h5py.Dataset] = {"/": f}
    f.visititems(lambda name, obj: found.__setitem__("/" + name, obj))
    return found


def _unequal(a, b) -> str:
    """Why two values are not bitwise equal ('' when they are)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return f"{a.dtype}{a.shape} against {b.dtype}{b.shape}"
    if a.dtype.kind == "O":
        return "" if a.tolist() == b.tolist() else "values differ"
    if a.tobytes() == b.tobytes():
        return ""
    flat = np.flatnonzero(a.reshape(-1).view(np.uint8).reshape(a.size, -1)
                          != b.reshape(-1).view(np.uint8).reshape(b.size, -1)) if a.size else []
    first = int(flat[0]) // max(a.dtype.itemsize, 1) if len(flat) else 0
    at = np.unravel_index(first, a.shape) if a.shape else ()
    return f"differs first at {list(map(int, at))}: {a[at]!r} against {b[at]!r}"


# ------------------------------------------------------------------------------ the storm


@dataclass
class Segment:
    """One subprocess of the storm: how it ended and what the hook reported."""

    returncode: int
    killed: bool  # SIGKILLed by the storm while running (the kill landed)
    in_checkpoint: int | None  # the step of the checkpoint write it died in (None: outside)
    in_copy: bool  # that write was a resume's copy's (simulate.driver.resume's scratch file)
    paused_at: tuple[int, int] | None  # a forced kill's (step, point)
    stepping_s: float  # from its first checkpoint write's beginning to its last one's end
    log: str


@dataclass
class Kill:
    moment: float  # the moment drawn, as a step of the run
    delay_s: float  # after its segment's first checkpoint write
    forced: bool
    landed: bool = False
    in_checkpoint: int | None = None
    point: int | None = None
    in_copy: bool = False  # the checkpoint write was a resume's copy's
    checkpoint_after: int | None = None  # the file's committed checkpoint after the kill
    anew: bool = False  # no checkpoint yet: the run was started anew


@dataclass
class StormResult:
    kills: list[Kill]
    steps: int
    reference_s: float
    storm_s: float
    differences: list[str] = field(default_factory=list)
    leftovers: list[str] = field(default_factory=list)

    @property
    def landed(self) -> int:
        return sum(k.landed for k in self.kills)

    @property
    def in_checkpoint(self) -> int:
        return sum(k.landed and k.in_checkpoint is not None for k in self.kills)

    @property
    def forced(self) -> int:
        return sum(k.landed and k.point is not None for k in self.kills)

    @property
    def equal(self) -> bool:
        return not self.differences and not self.leftovers

    def verdict(self) -> str:
        head = "BITWISE EQUAL" if self.equal else f"DIFFERENT ({len(self.differences)} differences)"
        return (f"kill storm: {head} to the uninterrupted run after {self.landed} SIGKILLs "
                f"({self.in_checkpoint} during checkpoint writes, {self.forced} forced) and "
                f"{self.landed} resumes; {self.steps} steps; storm {self.storm_s:.0f} s, "
                f"reference {self.reference_s:.0f} s")


def run_segment(cli_args: Sequence[str], *, kill_after: float | None = None,
                forced_point: float | None = None, env: dict[str, str] | None = None,
                timeout: float = 3600.0) -> Segment:
    """``taichi-adhesion CLI_ARGS`` in a subprocess under the hook. ``kill_after``: SIGKILL it
    this many seconds after its first checkpoint write begins; with ``forced_point`` (a
    fraction in [0, 1) of the write's points) inside the first checkpoint write that begins
    after that, instead. Neither: it runs to its end."""
    r, w = os.pipe()
    arm = kill_after if forced_point is not None else -1.0
    cmd = [sys.executable, "-m", HOOK_PROGRAM, str(w), repr(float(arm)),
           repr(float(forced_point or 0.0)), *cli_args]
    with open(os.devnull, "rb") as null:
        proc = subprocess.Popen(cmd, env=env, stdin=null, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, pass_fds=(w,))
    os.close(w)
    log: list[bytes] = []
    out: int | None = proc.stdout.fileno()
    reader = _Reports(r)
    start = time.monotonic()
    killed = False
    try:
        while True:
            now = time.monotonic()
            if now - start > timeout:
                proc.kill()
                raise TimeoutError(f"{' '.join(cli_args)}: no end after {timeout:.0f} s")
            deadline = reader.first + kill_after if reader.first is not None and \
                kill_after is not None and forced_point is None else None
            if deadline is not None and now >= deadline or reader.paused is not None:
                killed = _kill(proc)
                break
            wait = 0.5 if deadline is None else max(0.0, min(0.5, deadline - now))
            ready, _, _ = select.select([r] + ([out] if out is not None else []), [], [], wait)
            if out is not None and out in ready:
                log.append(os.read(out, 65536))
                out = out if log[-1] else None  # its output closed: the child is ending
            if r in ready and not reader.read():
                break  # the child is gone
        proc.wait()
        reader.drain()
        log.append(proc.stdout.read())
    finally:
        proc.stdout.close()
        os.close(r)
    stepping = reader.last_end - reader.first if reader.first is not None and \
        reader.last_end is not None else 0.0
    return Segment(proc.returncode, killed and proc.returncode == -signal.SIGKILL,
                   reader.inside if killed else None,
                   killed and reader.inside is not None and reader.in_copy,
                   reader.paused, stepping,
                   b"".join(log).decode(errors="replace"))


def _kill(proc: subprocess.Popen) -> bool:
    """SIGKILL ``proc`` if it still runs (True: it did)."""
    if proc.poll() is not None:
        return False
    proc.send_signal(signal.SIGKILL)
    return True


class _Reports:
    """The hook's lines, read from its pipe: when stepping began, the checkpoint write under
    way, a forced kill's stop."""

    def __init__(self, fd: int) -> None:
        self.fd, self.buffer = fd, b""
        self.first: float | None = None
        self.last_end: float | None = None
        self.inside: int | None = None
        self.in_copy = False  # the write under way is a resume's copy's: its first, on the scratch
        self.begins = 0
        self.paused: tuple[int, int] | None = None

    def read(self) -> bool:
        data = os.read(self.fd, 65536)
        self.buffer += data
        *lines, self.buffer = self.buffer.split(b"\n")
        for line in lines:
            word, *rest = line.decode().split(maxsplit=2)
            if word == "begin":
                self.first = time.monotonic() if self.first is None else self.first
                self.inside, self.begins = int(rest[0]), self.begins + 1
                self.in_copy = self.begins == 1 and len(rest) > 1 and rest[1].endswith(_COPY)
            elif word == "end":
                self.inside, self.last_end = None, time.monotonic()
            elif word == "pause":
                self.paused = (int(rest[0]), int(rest[1]))
        return bool(data)

    def drain(self) -> None:
        while self.read():
            pass


def kill_storm(run_args: Sequence[str], path: str | os.PathLike, reference: str | os.PathLike, *,
               kills: int = 20, forced: int | None = None, seed: int = 0,
               env: dict[str, str] | None = None,
               say: Callable[[str], None] = lambda text: None) -> StormResult:
    """Run ``taichi-adhesion run RUN_ARGS`` (without ``--out``) uninterrupted into
    ``reference``, then into ``path`` killed ``kills`` times (``forced`` of them inside
    checkpoint writes; default a quarter, at least one) and resumed each time, and compare
    the two files (module docstring). ``say``: progress lines."""
    path, reference = Path(path), Path(reference)
    for p in (path, reference, _scratch(path)):
        p.unlink(missing_ok=True)
    t0 = time.monotonic()
    ref = run_segment(["run", *run_args, "--out", str(reference)], env=env)
    if ref.returncode != 0:
        raise RuntimeError(f"the reference run failed (exit {ref.returncode}): {ref.log[-2000:]}")
    reference_s = time.monotonic() - t0
    steps = int(open_run(reference).observables["Fx"].step[-1])
    if ref.stepping_s <= 0:
        raise RuntimeError(f"the reference run {reference} wrote no checkpoint to time kills by")
    rate = steps / ref.stepping_s
    say(f"reference: {reference}, {steps} steps in {reference_s:.1f} s ({ref.stepping_s:.1f} s "
        f"stepping, {rate:.0f} steps/s)")
    rng = np.random.default_rng(seed)
    moments = np.sort(rng.uniform(0.0, steps, kills))
    n_forced = min(kills, max(1, kills // 4) if forced is None else forced)
    which = set(rng.choice(kills, size=n_forced, replace=False).tolist()) if kills else set()
    points = rng.uniform(0.0, 1.0, kills)
    storm: list[Kill] = []
    t0 = time.monotonic()
    fresh, done, at = True, False, 0
    for k, moment in enumerate(moments):
        delay = max(0.0, (moment - at) / rate)  # when the run resumed at step `at` is there
        kill = Kill(float(moment), float(delay), k in which)
        storm.append(kill)
        args = ["run", *run_args, "--out", str(path)] if fresh else ["run", "--resume", str(path)]
        seg = run_segment(args, kill_after=float(delay),
                          forced_point=float(points[k]) if kill.forced else None, env=env)
        if not seg.killed:
            if seg.returncode != 0:
                raise RuntimeError(f"segment {k + 1} failed (exit {seg.returncode}): "
                                   f"{seg.log[-2000:]}")
            say(f"kill {k + 1}/{kills}: the run completed before it (not landed)")
            done = True
            break
        kill.landed, kill.in_checkpoint, kill.in_copy = True, seg.in_checkpoint, seg.in_copy
        kill.point = seg.paused_at[1] if seg.paused_at else None
        kill.checkpoint_after = _checkpoint_step(path)
        if kill.checkpoint_after is None:
            if not fresh:
                raise RuntimeError(f"kill {k + 1} left {path} without its checkpoint")
            kill.anew = True
            path.unlink(missing_ok=True)
        fresh, at = kill.checkpoint_after is None, kill.checkpoint_after or 0
        where = (f"inside the checkpoint write of step {seg.in_checkpoint}"
                 + (" (the resume's copy)" if seg.in_copy else "")
                 + (f", forced at point {kill.point}" if kill.point is not None else "")
                 if seg.in_checkpoint is not None else "outside checkpoint writes")
        say(f"kill {k + 1}/{kills} at step ~{moment:.0f} ({delay:.2f} s), {where}; checkpoint "
            f"at step {kill.checkpoint_after}" + ("; started anew" if kill.anew else ""))
    if not done:
        args = ["run", *run_args, "--out", str(path)] if fresh else ["run", "--resume", str(path)]
        seg = run_segment(args, env=env)
        if seg.returncode != 0:
            raise RuntimeError(f"the last resume failed (exit {seg.returncode}): {seg.log[-2000:]}")
    storm_s = time.monotonic() - t0
    run = open_run(path)
    differences = [] if run.complete else [f"{path}: status {run.status}, not complete"]
    differences += compare_files(path, reference)
    leftovers = [str(p) for p in (_scratch(path),) if p.exists()]
    return StormResult(storm, steps, reference_s, storm_s, differences, leftovers)


def _scratch(path: Path) -> Path:
    return path.with_name(path.name + _COPY)


def _checkpoint_step(path: Path) -> int | None:
    """The committed checkpoint's step of ``path`` (None: no file, unreadable, none yet)."""
    try:
        found = read_checkpoint(path)
    except (OSError, ValueError, KeyError):
        return None
    return None if found is None else found[0]


def reciprocating_scene(t_end: float, *, leg: float = 20.0, vx: float = 1.0, load: float = 25.0,
                        record_every: int = 10, snapshot_every: int = 1000) -> str:
    """A scene file's text: relax 2, load 10, then pulls at ±``vx`` of ``leg`` time units back
    and forth up to ``t_end``, so that the ball stays over the slab however long the run."""
    lines = ["[scene]", 'name = "kill_storm"', f"load = {load!r}", f"record_every = {record_every}",
             f"snapshot_every = {snapshot_every}", "", "[[phase]]", 'name = "relax"',
             "duration = 2.0", 'ball = "rest"', "", "[[phase]]", 'name = "load"',
             "duration = 10.0", 'ball = "load"']
    for k in range(max(1, int(np.ceil((t_end - 12.0) / leg)))):
        lines += ["", "[[phase]]", f'name = "pull{k}"', f"duration = {leg!r}", 'ball = "pull"',
                  f"vx = {vx if k % 2 == 0 else -vx!r}"]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------ the hook


def hook_arguments(argv: Sequence[str]) -> tuple[int, float, float, list[str]]:
    """``FD ARM POINT CLI_ARGS...`` (what :func:`run_segment` passes :data:`HOOK_PROGRAM`) as
    the pipe's descriptor, the forced kill's delay (−1: none), its point in [0, 1) and the
    CLI's arguments; ValueError naming what is wrong."""
    if len(argv) < 3:
        raise ValueError(f"expected FD ARM POINT CLI_ARGS..., got {list(argv)!r}")
    try:
        fd, arm, point = int(argv[0]), float(argv[1]), float(argv[2])
    except ValueError:
        raise ValueError(f"FD ARM POINT = {' '.join(argv[:3])!r}: FD is an integer, ARM and "
                         "POINT numbers") from None
    if fd < 0 or not (arm == -1.0 or arm >= 0.0) or not 0.0 <= point < 1.0:
        raise ValueError(f"FD ARM POINT = {fd} {arm!r} {point!r}: allowed FD >= 0, ARM -1 "
                         "(no forced kill) or >= 0 seconds, POINT in [0, 1)")
    return fd, arm, point, list(argv[3:])


def hooked(fd: int, arm: float, point: float, cli_args: list[str],
           main: Callable[[list[str]], int]) -> int:
    """``main(cli_args)``, the CLI's, under the hook (module docstring), which reports on the
    pipe ``fd`` and, with ``arm`` >= 0, stops the first checkpoint write that begins ``arm``
    seconds after the first one at ``point`` (:func:`hook_arguments`)."""
    from ..io import writer

    write_checkpoint, whole_write = writer.RunWriter.write_checkpoint, writer._Whole.write
    state = {"first": None, "stop": None, "writes": 0, "step": 0, "last": 0}

    def report(text: str) -> None:
        os.write(fd, (text + "\n").encode())

    def pause() -> None:
        report(f"pause {state['step']} {state['writes']}")
        time.sleep(_PAUSE_S)
        os.kill(os.getpid(), signal.SIGKILL)

    def hooked_checkpoint(self, step, arrays):
        now = time.monotonic()
        state["first"] = now if state["first"] is None else state["first"]
        armed = 0.0 <= arm <= now - state["first"]
        last = len(arrays) + 3  # the checkpoint's dataset writes (_Checkpoints.write)
        state.update(step=int(step), writes=0, last=last,
                     stop=min(int(point * (last + 1)), last) if armed else None)
        report(f"begin {step} {self.path}")
        write_checkpoint(self, step, arrays)
        state["stop"] = None
        report(f"end {step}")

    def hooked_write(self, value):
        if state["stop"] is not None and state["writes"] == state["stop"]:
            pause()  # before this write: the ones before it done (and flushed, if they were)
        whole_write(self, value)
        if state["stop"] is not None:
            state["writes"] += 1
            if state["writes"] == state["stop"] == state["last"]:
                pause()  # the pointer written, not flushed

    writer.RunWriter.write_checkpoint = hooked_checkpoint
    writer._Whole.write = hooked_write
    return main(cli_args)

