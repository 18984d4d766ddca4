"""Reading a law's saved configuration (:meth:`~motionid.controllers.base.Law.to_dict`) back
into the law, whenever it was written.

A setting added after a file was written is missing from it; where today's default of that
setting differs from the value the law had before the setting existed, the file is read with
the old value (:data:`LEGACY_CONFIG`), so saved parameters keep their meaning.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

from motionid.controllers.neural import LEGACY_HIDDEN_SCALE
from motionid.controllers.registry import make_controller

#: Per law, the value each setting had before it existed, where today's default differs: the
#: networks' hidden pre-activation scale was 1 before ``hidden_scale`` was added.
LEGACY_CONFIG: MappingProxyType = MappingProxyType({
    "nn": MappingProxyType({"hidden_scale": LEGACY_HIDDEN_SCALE}),
    "nntd": MappingProxyType({"hidden_scale": LEGACY_HIDDEN_SCALE}),
})


def controller_from_dict(data: dict[str, Any]) -> Any:
    """Rebuild a controller from its saved configuration; a setting it lacks takes the value
    it had before the setting existed (:data:`LEGACY_CONFIG`).

    Raises
    ------
    MotionIdError
        For an unknown law or a setting it does not take.
    """
    key = str(data["controller"]).lower()
    options = {**LEGACY_CONFIG.get(key, {}), **{k: v for k, v in data.items() if k != "controller"}}
    return make_controller(key, **options)
