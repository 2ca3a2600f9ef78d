"""Offline analysis on the model core: cases in the paper's units, time histories, power
spectra, Poincare sections, Lyapunov exponents, response classification, parameter sweeps
(local processes or a Dask cluster), plots and the paper's figures."""
