"""The only code that calls FMI functions (through fmpy, ctypes and compiled code): FMU archives,
instances, their status checks, the calls compiled code makes and the FMU slaves' kernels."""
