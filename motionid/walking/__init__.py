"""The walking family: identification of the foot-placement (stepping) controller on the
engine (SPEC §8, source VI, D).

Modules, one idea each:

* :mod:`~motionid.walking_recording` — the walking recording (angles, belt speed, gait events).
* :mod:`~motionid.walking.reference` — Winter's average gait cycle, time-scaled; swing-path
  shapes from its kinematics; the plant's foot-placement law.
* :mod:`~motionid.walking.schedule` — which leg swings at which collocation node.
* :mod:`~motionid.walking.problem` — the problem description from a recording, and its parts
  of a result file.
* :mod:`~motionid.walking.initial` — the first guess of the states from the angles.
* :mod:`~motionid.walking.footplacement_blocks` — the NLP's per-interval blocks (open, swing
  and tie kinds) and the objective's constant Hessian, for the engine's assembly.
* :mod:`~motionid.walking.transcription` — the backward-Euler NLP of the closed loop on the
  engine, and the open-loop initialization.
* :mod:`~motionid.walking.identify` — multi-start identification through the engine's runner.
* :mod:`~motionid.walking.synthetic` — synthetic perturbed walking made by a known controller.
* :mod:`~motionid.walking.validation` — synthetic walking, then its identification.
"""
