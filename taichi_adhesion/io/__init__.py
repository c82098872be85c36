"""Run files (H5MD 1.1): ``h5md``, the entry point, re-exports the names of the modules of
each job (layout, encoding, writer, reader, repair, exports, xdmf); what a file records of its
inputs (``tree``); one module per export format (xyz, h5md3d; the XDMF sidecar is ``xdmf``).
NumPy and h5py only: nothing here imports Taichi."""
