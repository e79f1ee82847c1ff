"""Maps from a land mask stored as an image (PNG, or anything OpenCV reads) or a ``.npy`` array.

Row 0 of the file is the north edge of ``bbox``. A pixel is *bright* when its value is
above ``threshold``: for images the grey value scaled to [0, 1] (colour images are
converted to grey, alpha is ignored), for ``.npy`` the raw value (``bool`` arrays: True
is bright). ``land_is="light"`` (default) makes bright pixels land, e.g. a 0/1 or
0/255 mask with 1/255 = land, the convention of ``harness map export``;
``land_is="dark"`` makes dark pixels land (black land on white sea).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from harness.errors import MapError
from harness.maps import DEFAULT_MAX_PIXELS, GeoMap, MapSource, check_bbox, raster_shape

#: relative difference allowed between the pixel width and height implied by bbox
ASPECT_TOLERANCE = 0.01


def read_mask_values(path: Path) -> np.ndarray:
    """The file's pixel values as a 2-D float array (images scaled to [0, 1])."""
    if not path.is_file():
        raise MapError(f"image file {path} not found; pass --param path=FILE.png (or .npy)")
    if path.suffix.lower() == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise MapError(f"cannot read {path} as a .npy array ({exc})") from None
        if arr.ndim != 2 or arr.size == 0:
            raise MapError(f"{path} holds an array of shape {arr.shape}; need a 2-D land mask")
        if not (arr.dtype == bool or np.issubdtype(arr.dtype, np.number)):
            raise MapError(f"{path} holds {arr.dtype} values; need numbers or booleans")
        return arr.astype(np.float64)
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise MapError(f"cannot read {path} as an image (PNG, JPEG, TIFF, ...) or .npy array")
    if img.ndim == 3:
        if img.shape[2] == 4:
            img = img[:, :, :3]
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.shape[2] == 3 else img[:, :, 0]
    scale = float(np.iinfo(img.dtype).max) if np.issubdtype(img.dtype, np.integer) else 1.0
    return img.astype(np.float64) / scale


class ImageMap(MapSource):
    """Land mask from a PNG or .npy file placed on a given bounding box."""

    name: ClassVar[str] = "image"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}

    def __init__(self, path: str | None = None, bbox: Any = None, resolution: float | None = None,
                 threshold: float = 0.5, land_is: str = "light",
                 max_pixels: int = DEFAULT_MAX_PIXELS):
        if not path:
            raise MapError("map 'image' needs a file: --param path=FILE.png (or .npy)")
        if bbox is None:
            raise MapError("map 'image' needs the file's bounding box: "
                           "--param bbox=lon_min,lon_max,lat_min,lat_max")
        if land_is not in ("light", "dark"):
            raise MapError(f"land_is must be 'light' or 'dark', got {land_is!r}")
        try:
            self.threshold = float(threshold)
        except (TypeError, ValueError):
            raise MapError(f"threshold must be a number, got {threshold!r}") from None
        self.path = Path(str(path)).expanduser()
        self.bbox = check_bbox(bbox)
        self.max_pixels = int(max_pixels)
        self.resolution = None
        if resolution is not None:
            raster_shape(self.bbox, resolution, self.max_pixels)
            self.resolution = float(resolution)
        self.land_is = land_is

    def build(self) -> GeoMap:
        import cv2

        values = read_mask_values(self.path)
        bright = values > self.threshold
        land = bright if self.land_is == "light" else ~bright
        lon_min, lon_max, lat_min, lat_max = self.bbox
        h, w = land.shape
        if self.resolution is None:
            rx, ry = (lon_max - lon_min) / w, (lat_max - lat_min) / h
            if abs(rx - ry) > ASPECT_TOLERANCE * max(rx, ry):
                raise MapError(
                    f"{self.path}: a {w} x {h} image over {self.bbox} has non-square pixels "
                    f"({rx:.3g} x {ry:.3g} deg); pass --resolution to resample it")
            return GeoMap(land, self.bbox, (rx + ry) / 2, self.name)
        shape = raster_shape(self.bbox, self.resolution, self.max_pixels)
        if shape != land.shape:
            land = cv2.resize(land.astype(np.uint8), (shape[1], shape[0]),
                              interpolation=cv2.INTER_NEAREST).astype(bool)
        return GeoMap(land, self.bbox, self.resolution, self.name)
