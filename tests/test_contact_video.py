"""The contact video (plot/contact_video.py): one frame per contact-map record of the window,
an even frame size, frames that change with the record, a clear error for a run without map."""
import dataclasses

import numpy as np
import pytest

from cases import small_params
from taichi_adhesion.analysis import contact_map as cm
from taichi_adhesion.io.h5md import open_run
from taichi_adhesion.scene import paper
from taichi_adhesion.simulate.driver import run


@pytest.mark.slow
def test_one_frame_per_record_of_the_window(tmp_path):
    import imageio_ffmpeg

    from taichi_adhesion.plot.contact_video import write_contact_video

    params = small_params(adhesion={"kinetics": "bell", "k_on": 5.0, "k_off": 0.5,
                                    "dv_crit": float("inf")})
    scene = dataclasses.replace(paper(25.0).truncated(14.0), record_every=5, contact_every=5)
    run(tmp_path / "map.h5", params, scene, progress=False)
    plain = dataclasses.replace(scene, contact_every=0)
    run(tmp_path / "plain.h5", params, plain, progress=False)
    records = cm.contact_map(open_run(tmp_path / "map.h5"), skip=0.5).t
    window = records[records <= records[0] + 1.0 + 1e-9]
    info = write_contact_video(tmp_path / "map.h5", tmp_path / "map.mp4", skip=0.5, duration=1.0,
                               title="test")
    assert info.frames == len(window) >= 10
    assert info.width % 2 == 0 and info.height % 2 == 0
    reader = imageio_ffmpeg.read_frames(str(info.path))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8) for f in reader]
    assert tuple(meta["size"]) == (info.width, info.height) and len(frames) == info.frames
    assert np.abs(frames[0].astype(int) - frames[-1]).sum() > 0   # the cursor and profile move
    with pytest.raises(ValueError, match="no contact map"):
        write_contact_video(tmp_path / "plain.h5", tmp_path / "plain.mp4")
