import numpy as np

from graspds.data.synthetic_planning import PATCH_OBJECT, PATCHES, synthetic_planning_demos


def test_two_patch_demos_end_along_both_patches_and_miss_the_object():
    ds = synthetic_planning_demos("two_patches", n_demos=6, random_state=0)
    lo, hi = np.array(PATCH_OBJECT[0]), np.array(PATCH_OBJECT[1])
    for k, demo in enumerate(ds):
        (a, b) = PATCHES["top" if k % 2 == 0 else "bottom"]
        assert demo.end[1] == a[1] and a[0] < demo.end[0] < b[0]
        assert not np.any(np.all((demo.x > lo) & (demo.x < hi), axis=1))
    ends = np.array([d.end[0] for d in ds][::2])
    assert len(np.unique(ends)) == 3  # spread along the top patch, a region not a point
