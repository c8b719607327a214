"""Energy maps learned from demonstrations (thesis Ch. 5, Sec. 5.4) and the cost map of
Berenson et al. (2011) that cost-map planners use on the same data.

Public API::

    from graspds.energy import EnergyMap, DemonstrationCostMap

    energy = EnergyMap(gamma=80.0, C=10.0).fit(demos, targets=[x_star])
    h, grad = energy.value_and_gradient(x)      # one state: ~2 us compiled
    cost = DemonstrationCostMap().fit(demos)    # normalised distance to the demos
"""

from .cost_map import DemonstrationCostMap
from .demonstrations import demonstration_arrays
from .energy_map import EnergyMap

__all__ = ["DemonstrationCostMap", "EnergyMap", "demonstration_arrays"]
