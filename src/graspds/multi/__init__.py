"""Multi-attractor dynamical systems with the Augmented-SVM (thesis Ch. 3).

Public API::

    from graspds.multi import MultiAttractorDS, SVMSwitchingDS, ClassifierModulatedDS
    ds = MultiAttractorDS(gamma=1.0, C=10.0).fit([demos_a, demos_b, demos_c])
    ds.velocity(x)          # modulated velocity, Eqs. (3.1)-(3.2)
    ds.region(x)            # active class argmax_m h_m(x)
    ds.decision_values(x)   # h_m(x) for every class
    ds.rollout(x0)          # ends at the attractor of the region x0 is in

Module map: :mod:`.classes` (validation, pooled data), :mod:`.one_vs_all`
(constraint sets 3.3-3.5, alpha-SV bias), :mod:`.modulation` (Eqs. 3.1-3.2,
NumPy), :mod:`._kernels` (compiled single-state path), :mod:`.model` (estimators),
:mod:`.object_frame` (attractors moving with an object); analysis:
:mod:`.velocity_error` (e_m, k-fold CV, Fig. 3.7), :mod:`.roa` (r_ROA from meshed
iso-surfaces, Figs. 3.8, 3.13), :mod:`.kernel_width` (gamma maximising r_ROA under
the CV error).
"""

from .classes import MotionClasses, motion_classes
from .crossings import Crossings, boundary_crossings
from .kernel_width import KernelWidthChoice, choose_kernel_width
from .model import ClassifierModulatedDS, MultiAttractorDS, SVMSwitchingDS
from .modulation import modulate
from .object_frame import to_object_frame, world_velocity
from .roa import RegionOfAttraction, region_of_attraction
from .velocity_error import CrossValidation, cross_validate, velocity_error_pct

__all__ = [
    "ClassifierModulatedDS",
    "Crossings",
    "boundary_crossings",
    "CrossValidation",
    "KernelWidthChoice",
    "RegionOfAttraction",
    "choose_kernel_width",
    "cross_validate",
    "region_of_attraction",
    "velocity_error_pct",
    "MotionClasses",
    "MultiAttractorDS",
    "SVMSwitchingDS",
    "modulate",
    "motion_classes",
    "to_object_frame",
    "world_velocity",
]
