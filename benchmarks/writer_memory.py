"""The run writer's resident memory against the records it has written, at its own chunk cache
(io/writer._CACHED_CHUNKS chunks per extensible dataset) and at HDF5's default (1 MiB per
dataset, 256 of the 4 KiB chunks written here), each in a fresh process.

    python benchmarks/writer_memory.py [--records 100000] [--observables 50] [--every 10000]

Each process makes a RunWriter of ``--observables`` scalar observables (chunks of 512 records,
as a run's), appends ``--records`` records and prints its current RSS (/proc/self/statm) less
the RSS after the writer was made, every ``--every`` records, with the file's size.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = r"""
import sys
from pathlib import Path
import numpy as np
from taichi_adhesion.io import writer
from taichi_adhesion.studies.soak import current_rss_mib
records, observables, every, chunks = map(int, sys.argv[1:5])
path = sys.argv[5]
writer._CACHED_CHUNKS = chunks
names = [f"o{k}" for k in range(observables)]
w = writer.RunWriter(path, n_particles=1, box=np.array([[0.0, 0.0], [1.0, 1.0]]),
                     parameters={}, metadata={"creator_version": "bench"},
                     observables={n: () for n in names})
rss0, values = current_rss_mib(), {n: 1.0 for n in names}
for i in range(1, records + 1):
    w.write_observables(i, float(i), values)
    if i % every == 0:
        print(f"{i} {current_rss_mib() - rss0:.2f} {Path(path).stat().st_size / 2**20:.2f}",
              flush=True)
w.close()
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=100_000)
    ap.add_argument("--observables", type=int, default=50)
    ap.add_argument("--every", type=int, default=10_000)
    args = ap.parse_args()
    from taichi_adhesion.io.writer import _CACHED_CHUNKS
    variants = {f"the writer's ({_CACHED_CHUNKS} chunks)": _CACHED_CHUNKS,
                "HDF5's default (1 MiB = 256 chunks)": 256}
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, chunks in variants.items():
            out = subprocess.run([sys.executable, "-c", CHILD, str(args.records),
                                  str(args.observables), str(args.every), str(chunks),
                                  str(Path(tmp) / f"{chunks}.h5")],
                                 check=True, capture_output=True, text=True).stdout
            rows[label] = [line.split() for line in out.splitlines()]
    print(f"{args.observables} scalar observables, RSS growth (MiB) since the writer was made; "
          "file (MiB)")
    print("| records | " + " | ".join(rows) + " | file |")
    print("|---|" + "---|" * (len(rows) + 1))
    for k, (n, _, size) in enumerate(next(iter(rows.values()))):
        print(f"| {n} | " + " | ".join(r[k][1] for r in rows.values()) + f" | {size} |")


if __name__ == "__main__":
    main()
