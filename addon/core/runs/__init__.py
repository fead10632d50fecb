"""What a run is: the run request's door (request.py): its rows, the options each row kind takes, the one mode
rule and the route a row takes to its evaluator. May import: common, samplers, measures, scenes, render, figures,
refine."""
