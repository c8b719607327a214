import numpy as np
import pytest

from graspds.sim import SceneRenderer, save_clip, save_png


@pytest.mark.sim
def test_snapshot_shows_the_scene_and_clips_are_written(ball_scene, tmp_path):
    with SceneRenderer(ball_scene, 160, 120) as renderer:
        image = renderer.render("front")
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    assert image.std() > 10  # not a blank frame
    assert save_png(image, tmp_path / "a.png").stat().st_size > 0
    assert save_clip([image, image[::-1]], tmp_path / "a.gif").stat().st_size > 0
