"""`python -m sim life`: the Triangle of Life end to end in the twin."""
