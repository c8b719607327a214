"""Coupled Dynamical Systems (thesis Ch. 2): the CDS of a reach-to-grasp motion, a set of
them switched at run time, the single-mixture baseline, and alpha/beta from data."""

from .cds import CDS
from .coupling import check_coupling, euclidean_norm

__all__ = ["CDS", "check_coupling", "euclidean_norm"]
