"""The physics core: the beam and its modes (:mod:`~hydrofem.physics.beam`,
:mod:`~hydrofem.physics.cantilever`), the fluid (:mod:`~hydrofem.physics.fluid`), the thermal
spectrum of paper eq. ``eq:gx`` (:mod:`~hydrofem.physics.spectrum`), the modal hydrodynamic
matrix with axial flow (:mod:`~hydrofem.physics.modal`), the autocorrelation and ring-down
(:mod:`~hydrofem.physics.timedomain`) and the dimensionless numbers
(:mod:`~hydrofem.physics.diagnostics`). It knows Gamma only through the model contract
``gamma(reynolds)`` of :mod:`hydrofem.hydrodynamics`."""
