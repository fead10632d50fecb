"""Measures of point sets and images: discrepancies, spacing, spectra, pair correlation (analysis.py), psa's
aliasing measures, t-values and diaphony (frontier.py), error metrics (metrics.py), the integrand suite with exact
integrals and convergence slopes (integrands.py).
May import: common, samplers."""
