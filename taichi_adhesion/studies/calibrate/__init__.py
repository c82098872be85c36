"""Calibration as a search (issue 14): a seeded, resumable optuna search over readings ×
parameters for the best total margin of the paper's claims (``validation.total_margin``).

    taichi-adhesion calibrate SPACE.toml [--out DIR] [--table docs/calibration.md] [--trials N]
        [--confirm K] [--table-only] [--quiet]

Every trial is one point of the space: the base preset with the file's ``[set]`` and the
trial's values, run on the cheap screening protocol (the paper scene cut at ``t_end``, a subset
of the loads, overrides for speed such as f32 and a shorter dissipation cutoff), one process
per load (``jobs`` processes of ``threads`` Taichi threads, each through
``simulate.sweep.run_or_resume``), and scored claim by claim (``validation.evaluate_directory``). Then
the ``confirm`` best points run the confirmation protocol (the full paper scene at all nine
loads in f64, the field runs of Figures 4–5) and are scored again. The table of every point
tried goes to ``table`` (default docs/calibration.md), rewritten after every batch.

A space file::

    [search]
    preset = "calibrated"       # the base: presets.preset(NAME) (default: presets.DEFAULT)
    sampler = "tpe"             # tpe (optuna's seeded TPE) or random
    seed = 0
    trials = 120                # screening trials
    confirm = 3                 # the best screened points confirmed on the full protocol
    batch = 2                   # trials run at once (their loads share the processes)
    out = "runs/calibrate/x"    # default runs/calibrate/<file stem> (relative to the cwd)
    table = "docs/calibration.md"
    reference = "paper values"  # optional: a [[points]] name; the table lists what flips against it

    [set]                       # fixed overrides of the preset: GROUP.FIELD = value
    "adhesion.rule" = "glue"

    [space]                     # GROUP.FIELD = [choices] or {low, high[, log][, step]}
    "adhesion.detach" = ["displacement", "shear"]
    "adhesion.f_shear" = { low = 0.5, high = 4.0, log = true }
    "adhesion.seed" = { low = 0, high = 4 }          # integer bounds: an integer range

    [screen]                    # every key optional (defaults: SCREEN)
    t_end = 40.0
    loads = [-45, -10, -5, 25, 100]
    precision = "f32"
    jobs = 2
    threads = 1
    set = { "dissipation.cutoff" = 4.0 }

    [confirm]                   # every key optional (defaults: CONFIRM); fields = the Fig. 4–5 and hold runs
    t_end = 60.0
    loads = [-50, -45, -30, -20, -10, -5, 0, 25, 50, 75, 100]
    precision = "f64"
    fields = true

    [readings.glue_origin]      # optional: named readings, a searched choice "reading"
    "adhesion.rule" = "glue"
    "adhesion.detach" = "origin"

    [[points]]                  # optional: points screened first and always confirmed
    name = "paper values"
    reading = "glue_origin"
    "adhesion.f_shear" = 1.0    # a value for every [space] key, inside its range

With ``[readings]`` the space has one more choice, ``reading`` (every reading, in file order,
unless [space] lists some as ``reading = [...]``): each a set of GROUP.FIELD values that go
together (a rule and the keys it needs), so that the search draws no invalid combination of
them. ``[search] confirm_each = KEY`` also confirms the best screened point of each choice of
that searched key (``"reading"``: of each reading); ``[search] joint = [["carried",
"far_field"], …]`` reports for each set of claims how many points pass them all; ``[search]
reference = NAME`` (a [[points]] name) lists for every other confirmed point the claims whose
pass or fail differs from that point's: with the points a preset's values moved one at a time,
a sensitivity table.

Resumable: the optuna study lives in ``<out>/optuna.journal`` (or ``[search] journal``, a path
that can be committed so that a fresh clone resumes the search); each point's runs in
``<out>/<screen|confirm>/<id>/`` (id: a hash of the point's model parameters, scene and
precision), complete runs reused and interrupted ones resumed from their checkpoints; each
confirmation's results are recorded in the journal too (``records``), so that ``--table-only``
rewrites the table from the journal alone, without the run files. A search
killed and started again with the same file and out directory continues: finished trials are
not redone, a trial that was running is asked again with the same values (its finished runs
reused). Another space in the same out directory is refused, and so is the same file once
the base's values changed under it (a preset edited since the search began: the error names the
values; pinning the old ones in [set] resumes it).

The parts: ``space`` (the space file), ``execution`` (points and their runs), ``optuna_search``
(the study, screening, confirmation), ``records`` (the confirmations' results in the
journal), ``table`` (the markdown report), ``command`` (the whole search as one call,
``calibrate``; its parser is ``cli.studies``), ``carried`` (what carries the contact at each
screened point, docs/carried.md).
"""
from .command import calibrate, confirmed_rows
from .execution import (FIELD_EVERY, FIELD_SCENES, PENALTY, SLAB_FTOL, Point, Runner,
                        field_runs, make_point, point_id, point_runs, run_reusable)
from .optuna_search import best_values, chosen_values, confirm, optuna_study, search
from .space import (CONFIRM, LISTED, PAPER_LOADS, READING, SCREEN, Dimension, Protocol, Space,
                    apply, expand, load_space)
from .table import flips, held_out, machine, pass_counts, write_table

__all__ = ["calibrate", "confirmed_rows", "FIELD_EVERY", "FIELD_SCENES", "PENALTY",
           "SLAB_FTOL", "Point", "Runner", "field_runs", "make_point", "point_id", "point_runs",
           "run_reusable", "best_values", "chosen_values", "confirm", "optuna_study", "search",
           "CONFIRM", "LISTED", "PAPER_LOADS", "READING", "SCREEN", "Dimension", "Protocol",
           "Space", "apply", "expand", "load_space", "flips", "held_out", "machine",
           "pass_counts", "write_table"]
