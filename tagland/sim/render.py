"""Planar camera renderer: the ground and the board are planes, so each is one exact homography.

Frames: world NED (ground at down = 0), camera OpenCV (x right, y down, z out), pixels OpenCV
convention; `R_world_from_camera` maps camera-frame vectors to NED. For a nadir camera with yaw 0
the camera x (image right) is east, camera y (image down) is south and camera z is down.
Deck frame as `tagland.vision.board`: x forward (the deck's yaw), y right, z down.

Each frame is two inverse warps (`cv2.warpPerspective` with WARP_INVERSE_MAP): a tileable ground
texture over the whole frame (BORDER_WRAP, so the ground is endless), then the board texture into
the board's bounding box only (BORDER_TRANSPARENT). The board's plane may be tilted (deck roll and
pitch); decoy tags (`GroundTag`, grey cards lying on the ground) are drawn the same way, before
the board, which hides them where it covers them. Both textures are precomputed as mip levels
(factor 2, INTER_AREA) and the level is picked from the image's pixels per metre at the plane, so
the board neither aliases at 8 m nor blurs at 0.3 m (board level: 2 texels per pixel). A camera
with lens distortion gets the pinhole image remapped through its distortion (one cv2.remap).

`extent=(x1, y1)` renders only the frame's top-left part, for a reader that needs no more (a batch
trial's tracking detector reads its region of interest and nothing else): the same bytes in
[0:y1, 0:x1] as the whole frame. Only a top-left part can be exact: OpenCV 5's warp casts the
homography to float32 and evaluates each dst pixel (x, y) from its own row and column, so any other
origin (a shifted homography) rounds ~0.1 % of the pixels one grey level differently; and it takes
a scalar path (other rounding) for a row's last pixels past a multiple of the SIMD width, so the
part's width is a multiple of `EXTENT_COLUMNS`. `tests/vision/test_render.py` holds it to the bytes.
"""

from __future__ import annotations

import functools
import hashlib
import os
from dataclasses import dataclass
import tempfile
from pathlib import Path

import numpy as np

from tagland.frames import euler_to_R, nadir_camera_rotation, yaw_matrix
from tagland.vision.board import Board, BoardTag
from tagland.vision.camera import CameraModel
from tagland.vision.tag_images import board_texture

SKY_GREY = 180  # what rays that miss the ground show
GROUND_TILE_PX = 1024
GROUND_PX_PER_M = 25.0  # 0.04 m per texel: a 41 m tile; ~1 texel per image pixel at 8 m
BOARD_TOP_PX_PER_M = 1600.0  # drawn at this resolution, then downsampled into the mip levels
BOARD_MAX_LEVEL_PX_PER_M = 800.0  # sharp at 0.25 m (fx / 0.25 = 822 px/m)
BOARD_MIN_LEVEL_PX_PER_M = 10.0
# Board level: >= 2 texels per image pixel. Sampling a level just at the image's rate (1 texel per
# pixel) blurs the tag by the level's box filter plus the bilinear warp (~1.5 px): the 0.5 m tag
# was then found in 40 % of frames at 10 m (10 px) instead of 92 % (measured, 40 random frames).
BOARD_SUPERSAMPLE = 2.0
EXTENT_COLUMNS = 64  # a part's width is a multiple of this (of every SIMD width's 2 x lanes), or the frame's


DECOY_CARD = 1.5  # a decoy card's side / its tag's black edge (the white quiet zone is 1.25)


@dataclass(frozen=True)
class GroundTag:
    """A tag36h11 tag printed on a grey card lying on the ground (world NED, yaw from north)."""

    tag_id: int
    size_m: float
    north: float
    east: float
    yaw: float = 0.0


def ground_texture(seed: int, size: int = GROUND_TILE_PX, px_per_m: float = GROUND_PX_PER_M) -> np.ndarray:
    """A seeded, tileable, grass/tarmac-like grey texture with no sharp straight edges (no false tags).

    Band-limited 1/f noise (features from ~0.15 m to ~10 m) built in the Fourier domain, so it is
    periodic and tiles seamlessly; low contrast (grey 60..160).
    """
    rng = np.random.default_rng(seed)
    f = np.fft.fftfreq(size, d=1.0 / px_per_m)  # cycles per metre
    fr = np.sqrt(f[:, None] ** 2 + f[None, :] ** 2)
    fr[0, 0] = 1.0
    amp = (1.0 / fr) * np.exp(-((fr / 5.0) ** 2)) * (fr > 0.1)  # cut above ~5 cycles/m (0.2 m)
    spec = (rng.standard_normal((size, size)) + 1j * rng.standard_normal((size, size))) * amp
    n = np.real(np.fft.ifft2(spec))
    n = (n - n.mean()) / (n.std() + 1e-12)
    grain = np.real(np.fft.ifft2(np.fft.fft2(rng.standard_normal((size, size))) * np.exp(-((fr / 8.0) ** 2))))
    grain = grain / (grain.std() + 1e-12)
    g = 110.0 + 22.0 * n + 6.0 * grain
    return np.clip(g, 60, 160).astype(np.uint8)


GROUND_TEXTURE_VERSION = 1  # bump whenever ground_texture's output changes: it names the cache files


def _cache_dir() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "tagland"


def cached_ground_texture(seed: int, size: int = GROUND_TILE_PX, px_per_m: float = GROUND_PX_PER_M) -> np.ndarray:
    """`ground_texture(seed, size, px_per_m)`, kept in the user's cache directory.

    Building one takes ~0.4 s (three 1024x1024 FFTs), a large part of a short flight's run time;
    loading it back takes ~1 ms. The file is written atomically (a temporary file renamed into
    place) and is only a cache: unreadable, wrong-shaped or unwritable means it is rebuilt.
    """
    path = _cache_dir() / f"ground-v{GROUND_TEXTURE_VERSION}-{size}-{px_per_m:g}-{seed}.npy"
    try:
        tex = np.load(path, allow_pickle=False)
        if tex.shape == (size, size) and tex.dtype == np.uint8:
            return tex
    except (OSError, ValueError, EOFError):
        pass
    tex = ground_texture(seed, size, px_per_m)
    _write_cache(path, lambda f: np.save(f, tex, allow_pickle=False))
    return tex


def _write_cache(path: Path, save) -> None:
    """save(file) into `path` atomically (a temporary file renamed into place); a read-only home: nothing kept."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            save(f)
        os.replace(tmp, path)
    except OSError:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)


def _mips(top: np.ndarray, top_ppm: float, max_ppm: float, min_ppm: float) -> list[tuple[float, np.ndarray]]:
    """[(px_per_m, texture)] from the largest level <= max_ppm down to min_ppm, factor 2 each."""
    import cv2

    levels = []
    img, ppm = top, top_ppm
    while ppm > max_ppm * 1.0001:
        img = cv2.resize(img, (max(1, img.shape[1] // 2), max(1, img.shape[0] // 2)), interpolation=cv2.INTER_AREA)
        ppm /= 2.0
    while True:
        levels.append((ppm, img))
        if ppm / 2.0 < min_ppm or min(img.shape) < 4:
            break
        img = cv2.resize(img, (max(1, img.shape[1] // 2), max(1, img.shape[0] // 2)), interpolation=cv2.INTER_AREA)
        ppm /= 2.0
    return levels


BOARD_LEVELS_VERSION = 1  # bump whenever the board's levels change in a way `_board_levels_key` does not see


@functools.lru_cache(maxsize=4)
def _board_levels(board: Board) -> list[tuple[float, np.ndarray]]:
    """The board texture's mip levels, the same under every ground: a batch worker builds a renderer for each
    ground pattern it meets. Read only (the warps' source). Building them takes ~35 ms (the texture at
    BOARD_TOP_PX_PER_M, then the INTER_AREA halvings), 2 % of a short `tagland sim`; they are kept in the
    user's cache directory as the ground textures are (loading them back takes ~2 ms)."""
    path = _cache_dir() / f"board-levels-{_board_levels_key(board)}.npy"
    try:  # the levels' pixels per metre, then each level, one array after the other in one file
        with open(path, "rb") as f:
            ppm = np.load(f, allow_pickle=False)
            imgs = [np.load(f, allow_pickle=False) for _ in range(len(ppm))]
        if ppm.ndim == 1 and len(imgs) > 0 and all(i.dtype == np.uint8 and i.ndim == 2 for i in imgs):
            return list(zip(ppm.tolist(), imgs))
    except (OSError, ValueError, EOFError):
        pass
    top = board_texture(board, BOARD_TOP_PX_PER_M)
    levels = _mips(top, BOARD_TOP_PX_PER_M, BOARD_MAX_LEVEL_PX_PER_M, BOARD_MIN_LEVEL_PX_PER_M)

    def save(f):
        np.save(f, np.array([ppm for ppm, _ in levels]), allow_pickle=False)
        for _, img in levels:
            np.save(f, img, allow_pickle=False)

    _write_cache(path, save)
    return levels


def _board_levels_key(board: Board) -> str:
    """What the levels are made of: the board, the resolutions, the code that draws and halves them (the tag
    images' module and `_mips`), and the OpenCV and NumPy versions that run it."""
    import inspect

    import cv2

    from tagland.vision import tag_images

    parts = [repr(board), repr((BOARD_TOP_PX_PER_M, BOARD_MAX_LEVEL_PX_PER_M, BOARD_MIN_LEVEL_PX_PER_M)),
             Path(tag_images.__file__).read_text(), inspect.getsource(_mips), cv2.__version__, np.__version__]
    return f"v{BOARD_LEVELS_VERSION}-" + hashlib.sha1("\n".join(parts).encode()).hexdigest()[:16]


def _pick(levels: list[tuple[float, np.ndarray]], needed_ppm: float) -> tuple[float, np.ndarray]:
    """The smallest level still at least as fine as the image samples it (levels big -> small)."""
    best = levels[0]
    for ppm, img in levels:
        if ppm >= needed_ppm:
            best = (ppm, img)
    return best


class PlanarRenderer:
    """Grey images of the ground and the board, seen by `camera` (with its lens distortion, if any)."""

    def __init__(self, camera: CameraModel, board: Board, ground_seed: int = 0) -> None:
        self.camera = camera
        self.board = board
        # planes are drawn through an ideal pinhole camera `_pin`; with lens distortion that image
        # is then remapped once per frame into the distorted camera (`_lens_maps`)
        self._pin, self._maps = (camera, None) if not camera.has_distortion else _lens_maps(camera)
        self._Kinv = np.linalg.inv(self._pin.K)
        g = cached_ground_texture(ground_seed)
        # each level is stored as 3 x 3 tiles: shifted by whole tiles, the view stays inside the
        # texture, so warpPerspective keeps to its fast in-bounds path (BORDER_WRAP only as fallback)
        self._ground = [(ppm, np.tile(t, (3, 3))) for ppm, t in _mips(g, GROUND_PX_PER_M, GROUND_PX_PER_M, 1.0)]
        self._board = _board_levels(board)
        self._cards: dict[tuple[int, float], tuple[Board, list]] = {}  # decoy card textures
        W, H = self._pin.width, self._pin.height
        self._img_corners = np.array([[-0.5, -0.5, 1], [W - 0.5, -0.5, 1], [W - 0.5, H - 0.5, 1], [-0.5, H - 0.5, 1]]).T

    # -- homographies (image pixel -> texture pixel), all rays d = R_wc K^-1 p in NED -------------

    @staticmethod
    def _plane_map(delta: np.ndarray) -> np.ndarray:
        """Ray d (NED) from a camera at `delta` relative to a point on a horizontal plane ->
        homogeneous (north, east, 1) of the hit point relative to that point."""
        return np.array([[-delta[2], 0.0, delta[0]], [0.0, -delta[2], delta[1]], [0.0, 0.0, 1.0]])

    def render(self, cam_position_ned, R_world_from_camera, deck_pose, *, rng=None, noise_std: float = 0.0,
               blur_px: float = 0.0, exposure: float = 1.0, decoys: tuple[GroundTag, ...] = (),
               extent: tuple[int, int] | None = None) -> np.ndarray:
        """Grey uint8 (H, W) frame. deck_pose = (north, east, down of the board's top centre, yaw[, roll,
        pitch]), rad, the deck's ZYX angles in world NED. extent (x1, y1): only the top-left part of at
        least x1 columns and y1 rows (the whole frame's pixels there, byte for byte; module docstring)."""
        import cv2

        full_shape = (self._pin.height, self._pin.width)
        W, H = self._extent(extent, blur_px)
        C = np.asarray(cam_position_ned, dtype=np.float64).reshape(3)
        R = np.asarray(R_world_from_camera, dtype=np.float64).reshape(3, 3)
        RK = R @ self._Kinv  # pixel -> NED ray
        flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
        dz_corners = RK[2] @ self._img_corners  # ray "down" component at the image corners
        if C[2] >= 0.0 or np.all(dz_corners <= 1e-9):
            img = np.full((H, W), SKY_GREY, np.uint8)  # camera at/below ground or looking up
            sky = None
        else:
            # ground, world z = 0; camera centre reduced modulo the tile so numbers stay small
            depth = -C[2] / max(R[2, 2], 0.2)
            ppm, tex = _pick(self._ground, self._pin.fx / depth)
            tile = tex.shape[0] / 3.0 / ppm  # metres per tile
            delta = np.array([C[0] % tile + tile, C[1] % tile + tile, C[2]])  # camera over the middle tile
            S = np.array([[0.0, ppm, 0.0], [ppm, 0.0, 0.0], [0.0, 0.0, 1.0]])  # (n, e) -> (u = e, v = n)
            Hg = S @ self._plane_map(delta) @ RK
            img = cv2.warpPerspective(tex, Hg, (W, H), flags=flags, borderMode=cv2.BORDER_WRAP)
            sky = None if np.all(dz_corners > 1e-9) else self._sky_mask(RK)[:H, :W]
        for tag in decoys:
            card, levels = self._card(tag)
            self._draw_plane(img, C, R, RK, (tag.north, tag.east, 0.0, tag.yaw), flags, card, levels)
        self._draw_plane(img, C, R, RK, deck_pose, flags, self.board, self._board)
        if sky is not None:
            img[sky] = SKY_GREY
        if self._maps is not None:
            img = cv2.remap(img, self._maps[0], self._maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                            borderValue=SKY_GREY)
        return _imperfections(img, rng, noise_std, blur_px, exposure, full_shape)

    def _extent(self, extent: tuple[int, int] | None, blur_px: float) -> tuple[int, int]:
        """(W, H) to render for `extent`: the box blur reads up to its size beyond a pixel, so the part
        keeps that margin (or reaches the frame's own edge); the width rounded up to EXTENT_COLUMNS."""
        W, H = self._pin.width, self._pin.height
        if extent is None or self._maps is not None:  # the lens remap reads the pinhole image anywhere
            return W, H
        k = int(round(blur_px))
        margin = k if k >= 2 else 0
        x1, y1 = int(extent[0]) + margin, int(extent[1]) + margin
        return min(W, -(-max(x1, 1) // EXTENT_COLUMNS) * EXTENT_COLUMNS), min(H, max(y1, 1))

    def _card(self, tag: GroundTag) -> tuple[Board, list]:
        key = (tag.tag_id, tag.size_m)
        if key not in self._cards:
            side = DECOY_CARD * tag.size_m
            card = Board(self.board.family, (BoardTag(tag.tag_id, tag.size_m, (0.0, 0.0)),), side, side)
            ppm = min(BOARD_TOP_PX_PER_M, 2048 / side)
            self._cards[key] = (card, _mips(board_texture(card, ppm), ppm, BOARD_MAX_LEVEL_PX_PER_M, BOARD_MIN_LEVEL_PX_PER_M))
        return self._cards[key]

    def _draw_plane(self, img, C, R, RK, pose, flags, board: Board, levels) -> None:
        """Warp a board-like plane (its texture mip `levels`) at pose (n, e, d, yaw[, roll, pitch])."""
        import cv2

        n, e, d, yaw, *tilt = (float(v) for v in pose)
        part_h, part_w = img.shape  # the whole frame, or its top-left part (render's extent)
        Rz = yaw_matrix(yaw) if not any(tilt) else euler_to_R(tilt[0], tilt[1], yaw)  # world NED <- plane
        delta = Rz.T @ (C - np.array([n, e, d]))  # the camera in the plane's frame (z down)
        if delta[2] >= -1e-6:
            return  # camera at or below the plane: it cannot see its face
        corners_cam = (R.T @ (Rz @ board.outline_board().T + np.array([[n], [e], [d]]) - C[:, None])).T
        W, H = self._pin.width, self._pin.height
        if np.all(corners_cam[:, 2] > 1e-3):
            px = self._pin.K @ corners_cam.T
            px = (px[:2] / px[2]).T
            x0, y0 = np.floor(px.min(axis=0)).astype(int) - 1
            x1, y1 = np.ceil(px.max(axis=0)).astype(int) + 2
            x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, W), min(y1, H)
            if x0 >= x1 or y0 >= y1:
                return
            zmin = float(corners_cam[:, 2].min())
        else:
            x0, y0, x1, y1 = 0, 0, W, H
            zmin = 0.05
        if x0 >= part_w or y0 >= part_h:
            return  # none of it inside the part rendered
        ppm, tex = _pick(levels, BOARD_SUPERSAMPLE * self._pin.fx / max(zmin, 1e-3))
        b = board
        T = np.array([[0.0, ppm, b.width_m / 2 * ppm - 0.5], [-ppm, 0.0, b.length_m / 2 * ppm - 0.5], [0, 0, 1.0]])
        shift = np.array([[1.0, 0.0, x0], [0.0, 1.0, y0], [0.0, 0.0, 1.0]])
        Hb = T @ self._plane_map(delta) @ Rz.T @ RK @ shift  # roi pixel -> plane texture pixel
        # warped into the whole frame's box (so the same pixels), of which a part keeps its share
        inside = img[y0:y1, x0:x1]
        h, w = inside.shape
        roi = np.zeros((y1 - y0, x1 - x0), np.uint8)
        roi[:h, :w] = inside
        cv2.warpPerspective(tex, Hb, (x1 - x0, y1 - y0), dst=roi, flags=flags, borderMode=cv2.BORDER_TRANSPARENT)
        inside[:] = roi[:h, :w]

    def _sky_mask(self, RK: np.ndarray) -> np.ndarray:
        W, H = self._pin.width, self._pin.height
        xs, ys = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
        return RK[2, 0] * xs + RK[2, 1] * ys + RK[2, 2] <= 1e-9


def _lens_maps(camera: CameraModel, max_scale: float = 3.0):
    """(pinhole camera covering every ray of `camera`, (map_x, map_y) from camera pixels into it)."""
    W, H = camera.width, camera.height
    xs, ys = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
    rays = camera.unproject(np.stack([xs.ravel(), ys.ravel()], axis=1))
    xy = rays[:, :2] / rays[:, 2:3]  # ideal normalised coordinates of each distorted pixel
    fx, fy = camera.fx, camera.fy
    lo = np.maximum(xy.min(axis=0), [-max_scale * W / 2 / fx, -max_scale * H / 2 / fy])
    hi = np.minimum(xy.max(axis=0), [max_scale * W / 2 / fx, max_scale * H / 2 / fy])
    cx, cy = -lo[0] * fx + 1.0, -lo[1] * fy + 1.0
    Wp, Hp = int(np.ceil((hi[0] - lo[0]) * fx)) + 3, int(np.ceil((hi[1] - lo[1]) * fy)) + 3
    pin = CameraModel(Wp, Hp, np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]]))
    mx = (xy[:, 0] * fx + cx).reshape(H, W).astype(np.float32)
    my = (xy[:, 1] * fy + cy).reshape(H, W).astype(np.float32)
    return pin, (mx, my)


def _imperfections(img: np.ndarray, rng, noise_std: float, blur_px: float, exposure: float,
                   full_shape: tuple[int, int] | None = None) -> np.ndarray:
    """Exposure gain, defocus-like box blur of `blur_px` px, Gaussian noise (grey levels std).
    full_shape: of the whole frame when `img` is its top-left part (the noise is that frame's)."""
    import cv2

    if exposure != 1.0:
        img = cv2.convertScaleAbs(img, alpha=float(exposure))
    k = int(round(blur_px))
    if k >= 2:
        img = cv2.blur(img, (k, k))
    if noise_std > 0.0:
        rng = rng if rng is not None else np.random.default_rng(0)
        h, w = img.shape
        noise = _noise_window(rng, full_shape or img.shape)[:h, :w] * np.float32(noise_std)
        img = cv2.convertScaleAbs(img.astype(np.float32) + noise)  # rounds and saturates to 0..255
    return img


_NOISE_BANK: np.ndarray | None = None


def _noise_window(rng, shape) -> np.ndarray:
    """Unit Gaussian noise of `shape`: a window at a random offset (and sign) of a fixed bank.

    Drawing 300k normals costs ~3 ms a frame; a window of a seeded 1024x1024 bank costs ~0,
    and the choice of window comes from `rng`, so a run stays deterministic for its seed.
    """
    global _NOISE_BANK
    h, w = shape
    if _NOISE_BANK is None or _NOISE_BANK.shape[0] < h or _NOISE_BANK.shape[1] < w:
        size = max(1024, 2 * max(h, w))
        _NOISE_BANK = np.random.default_rng(12345).standard_normal((size, size), dtype=np.float32)
    y = int(rng.integers(0, _NOISE_BANK.shape[0] - h + 1))
    x = int(rng.integers(0, _NOISE_BANK.shape[1] - w + 1))
    win = _NOISE_BANK[y:y + h, x:x + w]
    return -win if rng.random() < 0.5 else win


def nadir_rotation(yaw: float = 0.0) -> np.ndarray:
    """R_world_from_camera of a nadir camera whose image top points along heading `yaw` (NED)."""
    return nadir_camera_rotation(yaw)  # yaw 0: camera x = east, camera y = south, camera z = down
