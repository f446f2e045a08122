"""The study pipeline: the problem as data (:mod:`~hydrofem.study.case`, read from TOML case
files by :mod:`~hydrofem.study.case_file`), :func:`~hydrofem.study.pipeline.solve` (a case
in, one Dataset of the schema :mod:`~hydrofem.study.schema` out; axial flow in
:mod:`~hydrofem.study.axial`) and the floor-gap sweep of :mod:`~hydrofem.study.sweep`."""
