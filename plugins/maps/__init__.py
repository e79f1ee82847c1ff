"""Built-in map plugins (import name ``harness_plugins.maps``).

``halifax`` / ``montreal`` / ``gshhs`` (GSHHG shorelines), the harbour catalogue
(``boston``, ``new-york``, ... :mod:`harness_plugins.maps.harbours`), ``mix`` (several
maps as one, plans in turn), ``shapefile`` (ESRI shapefile or
GeoJSON land polygons), ``image`` (PNG / ``.npy`` land mask), ``open-water`` (a box of sea without land) and the 10 x 10 grid maps
``toy-horizontal`` / ``toy-vertical`` / ``toy-diagonal``. See docs/maps.md.
"""

from harness.hookspecs import hookimpl


@hookimpl
def register_maps() -> list[type]:
    from harness_plugins.maps.gshhs import Gshhs, Halifax, Montreal
    from harness_plugins.maps.harbours import harbour_maps
    from harness_plugins.maps.image import ImageMap
    from harness_plugins.maps.mix import MixMap
    from harness_plugins.maps.open_water import OpenWater
    from harness_plugins.maps.shapefile import ShapefileMap
    from harness_plugins.maps.toy import ToyDiagonal, ToyHorizontal, ToyVertical

    return [Halifax, Montreal, Gshhs, MixMap, ShapefileMap, ImageMap,
            ToyHorizontal, ToyVertical, ToyDiagonal, OpenWater, *harbour_maps()]
