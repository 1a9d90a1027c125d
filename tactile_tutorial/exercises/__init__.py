"""Checkers for the notebooks' exercises, one module per notebook (Spinning Up style).

Each ``check_<name>(fn)`` calls the reader's function on a few inputs, compares it with the reference
solution kept beside it, prints what is right or wrong and returns a bool. A wrong answer never raises, so a
notebook with an unfinished exercise still runs top to bottom; the notebook's hidden solution cell asserts
that the checker passes on the reference.
"""
