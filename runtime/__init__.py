"""dualsteer runtime: load a generated model, simulate, write results.  Never imports SymPy."""
