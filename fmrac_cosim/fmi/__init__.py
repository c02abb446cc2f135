"""The only code that touches fmpy and ctypes: FMU archives, instances and their status checks."""
