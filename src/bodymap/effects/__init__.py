"""Effects: where the bodies' parts are relative to the world (paper Sec. III, the third
aspect of imitation beside states and actions).

- :mod:`~bodymap.effects.pairs`: a map's ``[[effects]]`` table (which demonstrator point each
  imitator frame follows);
- :mod:`~bodymap.effects.contacts`: the demonstrator's foot contacts, from the motion;
- :mod:`~bodymap.effects.targets`: each frame's target, relative and absolute, per step;
- :mod:`~bodymap.effects.metric`: the induced effect metric.

The package's own namespace holds what a map file needs (the pairs, which
:mod:`bodymap.correspondence` reads) and the contact labels; the targets and the metric are
imported from their modules.
"""

from bodymap.effects.contacts import CONTACT_DEFAULTS, source_contacts
from bodymap.effects.pairs import FOOT_POINTS, ROOT, EffectPair, effects_to_dicts, parse_effects

__all__ = [
    "CONTACT_DEFAULTS",
    "FOOT_POINTS",
    "ROOT",
    "EffectPair",
    "effects_to_dicts",
    "parse_effects",
    "source_contacts",
]
