"""The quality of a robot motion from the motion alone (issue 16's report): stance-foot
skating, ground penetration, floating, joint limits and saturation, self-collision, jitter,
effect error, CoM margin and foot steps (:mod:`bodymap.quality.figures` defines each),
computed by :func:`motion_quality` with vectorised forward kinematics over the frames
(:mod:`bodymap.quality.kinematics`)."""

from bodymap.quality.kinematics import LinkPoses, MotionKinematics
from bodymap.quality.motion import (
    EffectData,
    MotionQuality,
    QualityOptions,
    QualitySeries,
    SourceContacts,
    motion_quality,
)

__all__ = ["EffectData", "LinkPoses", "MotionKinematics", "MotionQuality", "QualityOptions",
           "QualitySeries", "SourceContacts", "motion_quality"]
