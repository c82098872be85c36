"""Videos S1–S3 (taichi_adhesion.plot.video, scripts/make_videos.py): a synthetic run rendered to
MP4 (no simulation), and the --quick pipeline end to end in a subprocess."""
from __future__ import annotations

import imageio.v2 as imageio
import pytest

from taichi_adhesion.analysis.runs import field_frame, last_snapshot_in
from taichi_adhesion.plot.video import frame_header, write_video
from test_figures import quick_dirs, run_script, synthetic_run


def read_mp4(path) -> tuple[int, tuple[int, ...], dict]:
    """Frame count, frame shape and metadata of an MP4 as imageio decodes it."""
    with imageio.get_reader(path, format="FFMPEG") as reader:
        meta = reader.get_meta_data()
        n, shape = 0, None
        for frame in reader:
            n, shape = n + 1, frame.shape
    return n, shape, meta


@pytest.mark.slow
def test_synthetic_run_makes_a_readable_h264_video(tmp_path):
    run = synthetic_run(tmp_path / "dense.h5", t_end=20.0, n_snapshots=101)
    info = write_video(run, tmp_path / "v.mp4", title="Video test", width_px=641, dpi=80,
                       progress=False)
    assert info.frames == 101 and info.width % 2 == 0 and info.height % 2 == 0
    n, shape, meta = read_mp4(info.path)
    assert n == 101 and shape == (info.height, info.width, 3)
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == 15.0


def test_frame_header_names_time_and_phase(tmp_path):
    run = synthetic_run(tmp_path / "r.h5", t_end=20.0, n_snapshots=21)
    k = last_snapshot_in(run, "pull")
    text = frame_header(run, field_frame(run, k), "Video S1")
    assert text.startswith("Video S1") and "P = 25" in text and "t =  20.00" in text
    assert "phase 3/3: pull" in text


def test_too_few_snapshots_is_an_error(tmp_path):
    run = synthetic_run(tmp_path / "coarse.h5")
    with pytest.raises(ValueError, match="needs at least 100"):
        write_video(run, tmp_path / "x.mp4", progress=False)
    assert not (tmp_path / "x.mp4").exists()


@pytest.mark.slow
def test_make_videos_quick(tmp_path_factory):
    runs, env = quick_dirs(tmp_path_factory)
    out = tmp_path_factory.mktemp("videos")
    run_script("make_videos.py", "--quick", "--runs", str(runs), "--out", str(out), "--jobs", "2",
               env=env)
    for name in ("S1_P25", "S2_P-40", "S3_P-5", "V1_P25", "V2_P25"):
        path = out / f"{name}.mp4"
        assert path.stat().st_size > 100_000, path
        n, (h, w, _), meta = read_mp4(path)
        assert n >= 100 and h % 2 == 0 and w % 2 == 0 and meta["codec"] == "h264"
