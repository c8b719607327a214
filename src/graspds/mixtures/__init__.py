"""Gaussian mixtures: EM fitting with BIC model selection, the anchored (constrained) mixture
of the CDS inference model, and Gaussian mixture regression."""

from .constrained import AnchoredGaussianMixture
from .gmm import GaussianMixture
from .gmr import GMR, gmr

__all__ = ["AnchoredGaussianMixture", "GMR", "GaussianMixture", "gmr"]
