"""Speed against error: study plans and points (sweep.py), what a study may claim (statistics.py: expected errors
over pattern draws, intervals, ties, bootstrap slopes), the study run in rounds (driver.py), method comparisons, the
plots (matplotlib, scripts only). May import: every other core package."""
