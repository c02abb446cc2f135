"""Coupling algorithms: how outputs reach inputs within one communication step.

- Gauss-Seidel (default): slaves step one after the other in ``order``; each reads the
  latest outputs, so a controller placed before the plant samples the plant at t_k and its
  output is held by the plant over [t_k, t_k + h) (sampled-data control with zero-order hold).
- Jacobi: every slave reads the outputs of t_k, then all step; a controller's output reaches
  the plant one period later.
"""

from __future__ import annotations

from typing import Protocol

from .system import System


class Algorithm(Protocol):
    name: str

    def do_step(self, t: float, dt: float) -> None: ...

    @property
    def description(self) -> dict[str, object]: ...


class _Coupling:
    """What both algorithms share: the stepping order, its slaves and the slave being stepped."""

    name: str

    def __init__(self, system: System, order: list[str]) -> None:
        self.system = system
        self.order = [system.names.index(n) for n in order]
        self._slaves = [system.slaves[system.names[i]] for i in self.order]
        self.current: int | None = None  # the slave being stepped, for error messages

    @property
    def description(self) -> dict[str, object]:
        return {"type": self.name, "order": [self.system.names[i] for i in self.order]}


class GaussSeidel(_Coupling):
    """Sequential coupling in a fixed order."""

    name = "gauss_seidel"

    def do_step(self, t: float, dt: float) -> None:
        system, values = self.system, self.system.values
        for i, slave in zip(self.order, self._slaves):
            self.current = i
            system.gather_inputs(i, values)
            slave.do_step(t, dt)
            system.read_outputs(i)


class Jacobi(_Coupling):
    """Parallel coupling: all slaves see the outputs of the previous communication point."""

    name = "jacobi"

    def do_step(self, t: float, dt: float) -> None:
        # every input is set before any output is read, so ``values`` still holds t_k's outputs
        system, values = self.system, self.system.values
        for i in self.order:
            self.current = i
            system.gather_inputs(i, values)
        for i, slave in zip(self.order, self._slaves):
            self.current = i
            slave.do_step(t, dt)
        for i in self.order:
            system.read_outputs(i)


def make_algorithm(kind: str, system: System, order: list[str]) -> Algorithm:
    return GaussSeidel(system, order) if kind == "gauss_seidel" else Jacobi(system, order)
