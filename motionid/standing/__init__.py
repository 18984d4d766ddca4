"""The standing-balance family: a two-link body on a moving platform under a feedback law.

The problem from a recording (:mod:`~motionid.standing.problem`), its midpoint/backward-Euler
transcription on the engine (:mod:`~motionid.standing.nlp`), nesting of simpler optima
(:mod:`~motionid.standing.nesting`), forward simulation, stability and practical stability,
and synthetic validation.
"""
