"""``python -m bodymap.retarget``: the robots and the ready-made maps."""

from bodymap.retarget.maps import map_names
from bodymap.robots import imitator_names

print("robots:", ", ".join(imitator_names()))
print("maps:", ", ".join(map_names()))
