"""A catalogue of named harbours beyond Halifax and Montreal (GSHHG full resolution).

Each entry is a map plugin of one fixed box, like ``halifax``: ``{name: boston}`` in a
suite. The boxes were checked the way Halifax was (docs/maps.md, "Harbour catalogue"):
water share, one connected navigable water body large enough for plans at the default
``d_max`` (0.02), and a picture. Where GSHHG's full resolution (about 200 m) is too coarse
for the real channel, the note says so and the box is the approach that does work.

:data:`HARBOURS` is the table; :func:`harbour_maps` makes one :class:`FixedBoxMap` class
per row (a third-party package adds a harbour the same way: subclass ``FixedBoxMap`` with
``name``, ``default_bbox`` and a one-line docstring, and register it).
"""

from __future__ import annotations

from typing import NamedTuple

from .gshhs import FixedBoxMap


class Harbour(NamedTuple):
    """One catalogue row: plugin name, box (lon_min, lon_max, lat_min, lat_max), coast type,
    a one-line description (what ``harness list --kind map`` shows) and a note on what the
    box leaves out (empty when nothing)."""

    name: str
    bbox: tuple[float, float, float, float]
    coast: str
    description: str
    note: str = ""


#: the catalogue; order = the order of tables and figures
HARBOURS: tuple[Harbour, ...] = (
    Harbour("boston", (-71.06, -70.90, 42.30, 42.40), "drumlin islands",
            "Boston Harbor and its islands, Massachusetts"),
    Harbour("new-york", (-74.10, -73.95, 40.55, 40.72), "estuary, narrows",
            "New York Harbor: Upper Bay, the Narrows and the top of Lower Bay"),
    Harbour("st-johns", (-52.80, -52.60, 47.50, 47.65), "open rocky coast",
            "St. John's, Newfoundland: the approach and the coast",
            "The harbour behind The Narrows (about 200 m wide) is below GSHHG's resolution; "
            "the box is the approach."),
    Harbour("vancouver", (-123.30, -123.00, 49.25, 49.35), "inlet",
            "Vancouver: English Bay, First Narrows and Burrard Inlet"),
    Harbour("rotterdam", (3.95, 4.20, 51.90, 52.02), "man-made port, river mouth",
            "Rotterdam / Europoort: Maasvlakte and the mouth of the Nieuwe Waterweg"),
    Harbour("elbe", (8.55, 8.90, 53.80, 53.95), "estuary",
            "The Elbe estuary at Cuxhaven, the approach to Hamburg",
            "At Hamburg the river is a thin ribbon in GSHHG (6 % water in the box lon "
            "9.75..10.05, lat 53.50..53.58 around the port); the box is the estuary."),
    Harbour("trondheimsfjord", (10.20, 10.60, 63.40, 63.50), "fjord",
            "Trondheimsfjord off Trondheim, Norway (gym-auv's area)"),
    Harbour("oslofjord", (10.50, 10.80, 59.75, 59.93), "fjord, skerries",
            "Inner Oslofjord and its islands, Norway"),
    Harbour("singapore", (103.70, 104.00, 1.18, 1.32), "strait, open water",
            "Singapore Strait south of the city, with the southern islands"),
    Harbour("sydney", (151.18, 151.32, -33.88, -33.80), "drowned river valley",
            "Sydney Harbour (Port Jackson) and its bays, Australia"),
    Harbour("bosphorus", (28.95, 29.10, 41.00, 41.12), "narrow strait",
            "Istanbul: the southern Bosphorus and the Golden Horn"),
    Harbour("hong-kong", (114.10, 114.25, 22.25, 22.33), "harbour between islands",
            "Hong Kong: Victoria Harbour and its western approach"),
    Harbour("san-francisco", (-122.55, -122.30, 37.75, 37.90), "bay, strait",
            "San Francisco Bay: the Golden Gate and the central bay"),
)


def _make(h: Harbour) -> type[FixedBoxMap]:
    lon0, lon1, lat0, lat1 = h.bbox
    doc = (f"{h.description} ({h.coast}), GSHHG.\n\nBox: lon {lon0:g}..{lon1:g}, "
           f"lat {lat0:g}..{lat1:g}." + (f" {h.note}" if h.note else ""))
    cls_name = "".join(part.capitalize() for part in h.name.split("-")) + "Harbour"
    return type(cls_name, (FixedBoxMap,), {"__doc__": doc, "name": h.name,
                                           "default_bbox": h.bbox, "coast": h.coast,
                                           "__module__": __name__, "__qualname__": cls_name})


def harbour_maps() -> list[type[FixedBoxMap]]:
    """One map plugin class per :data:`HARBOURS` row."""
    return [_MAPS[h.name] for h in HARBOURS]


_MAPS: dict[str, type[FixedBoxMap]] = {h.name: _make(h) for h in HARBOURS}
# module attributes, so the classes pickle by reference (Ray workers, multiprocessing)
globals().update({cls.__name__: cls for cls in _MAPS.values()})
