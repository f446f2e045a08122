"""Plumbing, below every layer of physics: input checks (:mod:`~hydrofem.utils.validation`),
files (:mod:`~hydrofem.utils.io`), execution (:mod:`~hydrofem.utils.parallel`,
:mod:`~hydrofem.utils.progress`) and display units (:mod:`~hydrofem.utils.units`)."""
