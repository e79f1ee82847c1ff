"""Maps from a land mask stored as an image (PNG, or anything OpenCV reads) or a ``.npy`` array.

Row 0 of the file is the north edge of ``bbox``. A pixel is *bright* when its value is
above ``threshold``: for images the grey value scaled to [0, 1] (colour images are
converted to grey, alpha is ignored), for ``.npy`` the raw value (``bool`` arrays: True
is bright). ``land_is="light"`` (default) makes bright pixels land, e.g. a 0/1 or
0/255 mask with 1/255 = land, the convention of ``harness map export``;
``land_is="dark"`` makes dark pixels land (black land on white sea).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from harness.config import PluginConfig, configure, hp
from harness.errors import MapError
from harness.files import check_input_file
from harness.maps import DEFAULT_MAX_PIXELS, GeoMap, MapSource, check_bbox, raster_shape

#: relative difference allowed between the pixel width and height implied by bbox
ASPECT_TOLERANCE = 0.01


def image_shape(path: Path) -> tuple[int, int]:
    """``(height, width)`` of an image or ``.npy`` file from its header, without decoding its
    pixels (a 1 MB PNG may hold 32,000 x 32,000 of them)."""
    check_input_file(path, "image file")
    if path.suffix.lower() == ".npy":
        try:
            arr = np.load(path, mmap_mode="r", allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise MapError(f"cannot read {path} as a .npy array ({exc})") from None
        if arr.ndim != 2 or arr.size == 0:
            raise MapError(f"{path} holds an array of shape {arr.shape}; need a 2-D land mask")
        return int(arr.shape[0]), int(arr.shape[1])
    from PIL import Image, UnidentifiedImageError

    limit, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None  # the size is what we ask
    try:
        with Image.open(path) as im:  # lazy: reads the header only
            return int(im.height), int(im.width)
    except (OSError, ValueError, UnidentifiedImageError) as exc:
        raise MapError(f"cannot read the size of {path} from its header ({exc}); give a PNG, "
                       "JPEG, TIFF or BMP image or a .npy array") from None
    finally:
        Image.MAX_IMAGE_PIXELS = limit


def read_bright(path: Path, threshold: float, max_pixels: int) -> np.ndarray:
    """Which pixels of the file are *bright* (above ``threshold``: for images the grey value
    scaled to [0, 1], for ``.npy`` the raw value), as a boolean array. The pixel count is read
    from the header and refused above ``max_pixels`` before anything is decoded, and no copy of
    the pixels larger than the boolean mask is made."""
    if not path.exists():
        raise MapError(f"image file {path} not found; pass --param path=FILE.png (or .npy)")
    h, w = image_shape(path)
    if h * w > max_pixels:
        raise MapError(f"{path} is {w:,} x {h:,} = {h * w:,} pixels, more than max_pixels "
                       f"({max_pixels:,}); downsample the image (or raise max_pixels)")
    if path.suffix.lower() == ".npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            raise MapError(f"cannot read {path} as a .npy array ({exc})") from None
        if not (arr.dtype == bool or np.issubdtype(arr.dtype, np.number)):
            raise MapError(f"{path} holds {arr.dtype} values; need numbers or booleans")
        return np.asarray(arr > threshold)
    import cv2

    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise MapError(f"cannot read {path} as an image (PNG, JPEG, TIFF, ...) or .npy array")
    if img.ndim == 3:
        if img.shape[2] == 4:
            img = img[:, :, :3]
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.shape[2] == 3 else img[:, :, 0]
    if np.issubdtype(img.dtype, np.integer) and img.dtype.itemsize <= 2:
        top = int(np.iinfo(img.dtype).max)  # a table of the 256 or 65,536 grey levels
        return (np.arange(top + 1, dtype=np.float64) / top > threshold)[img]
    scale = float(np.iinfo(img.dtype).max) if np.issubdtype(img.dtype, np.integer) else 1.0
    return img / scale > threshold


@dataclass
class ImageConfig(PluginConfig):
    """``image``'s parameters: the file, where it lies and how to read it."""

    path: str | None = hp(None, "the PNG / JPEG / TIFF image or .npy array (required)")
    bbox: Any = hp(None, "lon_min,lon_max,lat_min,lat_max the image covers (required)")
    resolution: float | None = hp(None, "degrees per pixel to resample to (default: the "
                                        "image's own pixels, which must be square)")
    threshold: float = hp(0.5, "brightness (0..1) above which a pixel is light")
    land_is: str = hp("light", "which pixels are land: light or dark")
    max_pixels: int = hp(DEFAULT_MAX_PIXELS, "largest raster, in pixels")

    def __post_init__(self) -> None:
        if not self.path:
            raise MapError("map 'image' needs a file: --param path=FILE.png (or .npy)")
        if self.bbox is None:
            raise MapError("map 'image' needs the file's bounding box: "
                           "--param bbox=lon_min,lon_max,lat_min,lat_max")
        if self.land_is not in ("light", "dark"):
            raise MapError(f"land_is must be 'light' or 'dark', got {self.land_is!r}")
        try:
            self.threshold = float(self.threshold)
        except (TypeError, ValueError):
            raise MapError(f"threshold must be a number, got {self.threshold!r}") from None
        self.bbox = check_bbox(self.bbox)
        if self.resolution is not None:
            raster_shape(self.bbox, self.resolution, int(self.max_pixels))
            self.resolution = float(self.resolution)


class ImageMap(MapSource):
    """Land mask from a PNG or .npy file placed on a given bounding box."""

    name: ClassVar[str] = "image"
    capabilities: ClassVar[dict[str, Any]] = {"env_kind": "nav"}
    Config: ClassVar[type] = ImageConfig

    def __init__(self, *args: Any, **params: Any):
        c = self.config = configure(self, "map", args, params)
        self.threshold = c.threshold
        self.path = Path(str(c.path)).expanduser()
        self.bbox = c.bbox
        self.max_pixels = int(c.max_pixels)
        self.resolution = c.resolution
        self.land_is = c.land_is

    def build(self) -> GeoMap:
        import cv2

        bright = read_bright(self.path, self.threshold, self.max_pixels)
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
