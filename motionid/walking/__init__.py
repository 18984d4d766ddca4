"""Walking: identification of the foot-placement (stepping) controller (SPEC §8, source VI, D).

Modules, one idea each:

* :mod:`~motionid.walking.recording` — the walking recording (angles, belt speed, gait events).
* :mod:`~motionid.walking.reference` — Winter's average gait cycle, time-scaled; swing-path
  shapes from its kinematics.
* :mod:`~motionid.walking.schedule` — which leg swings at which collocation node.
* :mod:`~motionid.walking.transcription` — the backward-Euler NLP of the closed loop.
* :mod:`~motionid.walking.synthetic` — synthetic perturbed walking made by a known controller.
* :mod:`~motionid.walking.identify` — multi-start identification and its result.
"""
