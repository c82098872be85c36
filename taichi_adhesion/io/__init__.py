"""Run files: the H5MD writer and reader (with the parameter tree's encoder and the XDMF
sidecar), what a file records of its inputs (``tree``), and one module per export format.
NumPy and h5py only: nothing here imports Taichi."""
