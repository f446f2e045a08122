"""Physical constants (SI, exact CODATA 2018 values where defined)."""

#: Boltzmann constant k_B in J/K (exact since the 2019 SI redefinition).
BOLTZMANN = 1.380649e-23
