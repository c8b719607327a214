import numpy as np

from graspds.data import DemoSet
from graspds.ds import LinearDS
from graspds.ds.reproduction import reproduction_error


def _linear_demos(A, starts, dt=0.01, n=300):
    trajectories = []
    for x0 in starts:
        xs = [np.asarray(x0, float)]
        for _ in range(n - 1):
            xs.append(xs[-1] + dt * (A @ xs[-1]))
        trajectories.append((dt * np.arange(n), np.array(xs)))
    return DemoSet.from_arrays(trajectories, attractor=[0.0, 0.0], end_atol=1.0)


def test_the_generating_system_reproduces_its_demos_exactly():
    A = np.array([[-2.0, 1.0], [-1.0, -2.0]])
    demos = _linear_demos(A, [[5.0, 0.0], [0.0, 4.0]])
    assert reproduction_error(LinearDS(A=A), demos) < 0.1  # only the tail after the stop tolerance
    wrong = reproduction_error(LinearDS(A=np.array([[-2.0, -1.0], [1.0, -2.0]])), demos)
    assert wrong > 100.0
