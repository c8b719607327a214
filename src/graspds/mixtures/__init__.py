"""Gaussian mixtures: EM fitting with BIC model selection, and Gaussian mixture regression."""

from .gmm import GaussianMixture
from .gmr import GMR, gmr

__all__ = ["GMR", "GaussianMixture", "gmr"]
