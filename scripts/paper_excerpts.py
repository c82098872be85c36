"""tests/data/paper_excerpts.json: the paragraphs of the paper that the validation claims quote
(analysis/validation.py, each Spec's ``quote``), so that every clone checks the quotes against
the paper's words (tests/test_validation.py) and, where the paper is present, the paragraphs
against the paper itself. The paper is open access under CC BY 4.0; the file names it.

    python scripts/paper_excerpts.py [--paper ../shared/paper/computation-12-00107.md]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from taichi_adhesion.analysis.validation import SPECS

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT.parent / "shared" / "paper" / "computation-12-00107.md"
OUT = ROOT / "tests" / "data" / "paper_excerpts.json"
SOURCE = ("Modeling Density Waves and Circulations in Vertical Cross-Section in Adhesive Contacts. "
          "Computation 12(5), 107 (2024), doi:10.3390/computation12050107")
LICENSE = ("CC BY 4.0 (https://creativecommons.org/licenses/by/4.0/): the paragraphs below are "
           "quoted unchanged from the article named in 'source'")


def excerpts(text: str) -> list[str]:
    """The paragraphs of ``text`` (split at blank lines) holding a quote of SPECS, in the
    paper's order; SystemExit naming a quote that no single paragraph holds."""
    paragraphs = [p.strip() for p in text.split("\n\n") if p.strip()]
    keep = set()
    for spec in SPECS:
        for quote in spec.quote:
            found = [i for i, p in enumerate(paragraphs) if quote in p]
            if not found:
                sys.exit(f"paper_excerpts: {spec.key}'s quote is in no paragraph of the paper: "
                         f"{quote!r}")
            keep.add(found[0])
    return [paragraphs[i] for i in sorted(keep)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paper", type=Path, default=PAPER)
    args = ap.parse_args()
    if not args.paper.exists():
        sys.exit(f"paper_excerpts: {args.paper} does not exist: pass --paper PATH")
    doc = {"source": SOURCE, "license": LICENSE,
           "generated_by": "python scripts/paper_excerpts.py",
           "paragraphs": excerpts(args.paper.read_text())}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    print(f"wrote {OUT}: {len(doc['paragraphs'])} paragraphs")


if __name__ == "__main__":
    main()
