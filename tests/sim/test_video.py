"""The onboard video writer: every frame lands, colours and greys survive the YUV conversion."""

import av
import numpy as np

from tagland.sim.video import VideoWriter


def test_frames_decode_back_with_their_colours(tmp_path):
    path = tmp_path / "v.mp4"
    w = VideoWriter(path, 64, 48, 30.0)
    colours = [(0, 0, 255), (0, 255, 0), (255, 0, 0), (40, 40, 40)]  # BGR: red, green, blue, dark grey
    for bgr in colours * 3:
        w.write(np.full((48, 64, 3), bgr, np.uint8))
    w.write(np.full((48, 64), 200, np.uint8))  # a grey frame is accepted as is
    w.close()
    with av.open(str(path)) as c:
        frames = [f.to_ndarray(format="bgr24") for f in c.decode(video=0)]
    assert len(frames) == 13 and frames[0].shape == (48, 64, 3)
    for got, want in zip(frames, colours * 3):
        assert np.abs(got.reshape(-1, 3).mean(axis=0) - want).max() < 12
    assert abs(frames[-1].mean() - 200) < 6
