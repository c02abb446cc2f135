"""The master: the system of connected slaves, the coupling algorithm, the execution loop."""
