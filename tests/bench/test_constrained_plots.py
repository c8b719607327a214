"""The top-view figure of the bolt-channel task is written as a PNG."""

import importlib.util
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed (pip install --no-deps robosuite==1.5.2)",
                allow_module_level=True)


@pytest.mark.sim
def test_tool_path_figure_is_written_with_one_line_pair_per_demo(tmp_path):
    from graspds.bench.constrained.plots import save_tool_path_figure, tool_path_figure
    from graspds.data.tool_use_demos import ToolUseDemo
    from graspds.sim import ToolPathConfig

    t = np.linspace(0, 1, 5)
    p = np.column_stack([np.linspace(0.3, 0.4, 5), np.zeros(5), np.full(5, 0.1)])
    R = np.tile(np.eye(3), (5, 1, 1))
    demos = [ToolUseDemo(t, p, R, p + 0.01, R, success=ok, name=str(ok)) for ok in (True, False)]
    fig = tool_path_figure(ToolPathConfig(), demos)
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert "EE (success)" in labels and "EE (fail)" in labels
    out = save_tool_path_figure(ToolPathConfig(), demos, tmp_path / "top.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
