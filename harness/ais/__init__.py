"""AIS position reports: readers, cleaning, resampling to the simulation step, synthetic traffic.

Readers (:func:`read_ais`; every layout needs a header row, column names are
case-insensitive, extra columns are ignored):

* ``mmsi,time,lon,lat[,sog,cog]`` — the harness's own layout (what :func:`write_ais_csv`
  and ``harness ais synth`` write);
* ``mmsi,event_time,x,y,sog,cog`` — the authors' layout (``x`` = longitude, ``y`` = latitude);
* NOAA / MarineCadastre's ``MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,...``;
* raw NMEA ``!AIVDM`` / ``!AIVDO`` sentences (:func:`read_nmea`, needs the optional
  ``pyais`` package: ``pip install 'vessel-harness[ais]'``); position reports (types 1, 2,
  3, 18, 19, 27) are kept. Each line needs a time: a tag block ``\\c:<unix seconds>*hh\\``,
  a leading timestamp (``2019-03-07T14:04:56Z !AIVDM,...`` or ``1551967496 !AIVDM,...``) or a
  trailing ``,<unix seconds>`` after the checksum.

Times are ISO-8601 (read as UTC) or numbers (seconds). Bad rows never stop a load: each
is counted under a reason in the :class:`LoadReport` (``data.report``) and dropped. A
missing or unreadable file, or a file without one usable report, raises
:class:`~harness.errors.ConfigError` (a ``HarnessError``).

Cleaning happens in stages, all counted in the report:

1. reading (:func:`read_ais`): unparseable rows, bad MMSIs (not a positive integer of at
   most 9 digits), bad times, invalid positions (missing, out of range, the AIS
   "not available" values 181/91, and 0,0), duplicates (same MMSI and time: the first wins);
2. against a map (:func:`clean_ais`): reports outside the map or on land, and "jumps"
   (a report implying more than ``max_speed_kn`` from the vessel's previous kept report);
3. resampling (:func:`resample_tracks`): each vessel's reports are split into tracks at
   gaps longer than ``max_gap_s`` and every track is linearly interpolated in time onto the
   simulation grid ``t0 + k * time_step``; tracks too short to cover one grid point are
   dropped.

:func:`load_traffic` runs all three. :func:`synthetic_traffic` makes traffic for maps
without AIS: vessels sailing planner paths between random water points at 5–15 knots
(SYNTHETIC data, never real vessels; MMSIs from 900000001).

Units: one knot is one nautical mile (1852 m) per hour, and one nautical mile is one minute
of latitude, so 1 kn = 1/60 degree of latitude per hour = 1/216,000 degree/s northwards;
eastwards one degree of longitude is ``cos(latitude)`` times shorter, so 1 kn =
1 / (216,000 cos(lat)) degree of longitude per second. Distances in nautical miles are
``60 * hypot(dlon * cos(lat), dlat)`` (an equirectangular approximation, exact to well
under 0.1 % over a harbour).

The code lives in :mod:`harness.ais.data` (``AISData``, ``LoadReport``, units),
:mod:`harness.ais.readers` (CSV / NMEA readers and writers), :mod:`harness.ais.tracks`
(cleaning, resampling, ``Tracks``) and :mod:`harness.ais.synth` (synthetic traffic); this
module re-exports all of it.
"""

from harness.ais.data import (
    DROP_REASONS,
    KNOT_DEG_LAT_PER_S,
    MAX_RESAMPLED_POINTS,
    SYNTHETIC_EPOCH,
    SYNTHETIC_MMSI,
    AISData,
    LoadReport,
    distance_nm,
    finish_reports,
    knots_to_deg_per_s,
)
from harness.ais.readers import (
    COLUMN_ALIASES,
    POSITION_TYPES,
    REQUIRED,
    SNIFF_LINES,
    iter_sentences,
    load_ais,
    read_ais,
    read_ais_csv,
    read_nmea,
    write_ais_csv,
)
from harness.ais.synth import synthetic_traffic
from harness.ais.tracks import Tracks, clean_ais, load_traffic, resample_tracks

__all__ = [
    "AISData", "COLUMN_ALIASES", "DROP_REASONS", "KNOT_DEG_LAT_PER_S", "LoadReport",
    "MAX_RESAMPLED_POINTS", "POSITION_TYPES", "REQUIRED", "SNIFF_LINES", "SYNTHETIC_EPOCH",
    "SYNTHETIC_MMSI", "Tracks", "clean_ais", "distance_nm", "finish_reports", "iter_sentences",
    "knots_to_deg_per_s", "load_ais", "load_traffic", "read_ais", "read_ais_csv", "read_nmea",
    "resample_tracks", "synthetic_traffic", "write_ais_csv",
]
