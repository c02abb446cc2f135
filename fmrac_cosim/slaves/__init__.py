"""Participants of a co-simulation: FMU slaves and Python slaves behind one protocol."""
