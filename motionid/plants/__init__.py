"""Body-dynamics models."""

from motionid.plants.anthropometry import SegmentParameters
from motionid.plants.base import Plant
from motionid.plants.standing import StandingPlant

__all__ = ["Plant", "SegmentParameters", "StandingPlant", "plant_from_dict"]


def plant_from_dict(data: dict) -> Plant:
    """Rebuild a plant from :meth:`Plant.to_dict` output."""
    from motionid.errors import MotionIdError

    kinds = {"standing": StandingPlant}
    kind = data.get("plant")
    if kind not in kinds:
        raise MotionIdError(f"unknown plant {kind!r}; known: {sorted(kinds)}")
    return kinds[kind].from_dict(data)
