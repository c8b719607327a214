"""Coupled Dynamical Systems (thesis Ch. 2): the CDS of a reach-to-grasp motion, a set of
them switched at run time, the single-mixture baseline, and alpha/beta from data."""

from .cds import CDS
from .coupling import check_coupling, euclidean_norm
from .implicit import ImplicitCouplingDS
from .parameters import CouplingFromHandSpeed, CouplingGrid, fit_coupling_grid, pre_perturbation_speed
from .switching import CDSSet

__all__ = ["CDS", "CDSSet", "CouplingFromHandSpeed", "CouplingGrid", "ImplicitCouplingDS", "check_coupling",
           "euclidean_norm", "fit_coupling_grid", "pre_perturbation_speed"]
