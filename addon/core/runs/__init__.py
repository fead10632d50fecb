"""What a run is: the run request's door (request.py: its rows, the options each row kind takes, the one mode rule,
the route a row takes to its evaluator) and the one typed request built through it (run_request.py: RunRequest, its
identity). May import: common, samplers, measures, scenes, render, figures, refine."""
