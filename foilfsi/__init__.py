"""foilfsi, the application: the command line, the studies, the sweeps and the recordings.

`foilfsi.cli` is the ``foilfsi`` command (one module per sub-command in `foilfsi.commands`);
`foilfsi.studies` holds the 1D-vs-3D comparison, the benchmark suite and the mesh-convergence
studies; `foilfsi.sweeps` runs many FSI cases on dask; `foilfsi.recording` writes rerun recordings and
`foilfsi.viewer` opens them in the real viewer. The physics lives in the library packages below:
`hydrofoil`, `beam1d`, `fem3d`, `bem` and `coupling`.
"""

__all__: list[str] = []
