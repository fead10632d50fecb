"""What a run is: the typed run request every entry point builds (request.py), its rows, the mode rule and
the route a row takes to its evaluator."""
