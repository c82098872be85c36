"""Drawing runs: the paper's figures and the videos (matplotlib). Reads files only; nothing here
imports Taichi."""
