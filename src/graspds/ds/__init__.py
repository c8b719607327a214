"""Dynamical systems ``xdot = f(x)``: the base contract and the learned models."""

from .base import BatchRollout, DynamicalSystem, StatePerturbation, Trajectory
from .gmrds import GMRDS, MixtureDS
from .linear import LinearDS
from .lpvds import LPVDS
from .mean_trajectory import MeanTrajectoryDS
from .pose_field import RelativePoseField
from .seds import SEDS

__all__ = ["BatchRollout", "DynamicalSystem", "GMRDS", "LPVDS", "LinearDS", "MeanTrajectoryDS", "MixtureDS", "RelativePoseField", "SEDS",
           "StatePerturbation", "Trajectory"]
