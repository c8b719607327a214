"""Dynamical systems ``xdot = f(x)``: the base contract and the learned models."""

from .base import BatchRollout, DynamicalSystem, Perturbation, Trajectory
from .linear import LinearDS

__all__ = ["BatchRollout", "DynamicalSystem", "LinearDS", "Perturbation", "Trajectory"]
