"""``harness/VesselNav-v0``, one vessel on a real map: its settings (:mod:`~.settings`), the
navigation core shared with the multi-vessel env (:mod:`~.core`), plan sampling
(:mod:`~.plans`), moving traffic (:mod:`~.traffic`), the environment (:mod:`~.env`), a mix of
maps behind one env (:mod:`~.mixed`) and scenario sets (:mod:`~.scenarios`)."""
