"""The exoskeleton foot-placement controller as real-time software (SPEC §9, source chapter VII).

:mod:`~motionid.exo.controller` holds the 200 Hz step; :mod:`~motionid.exo.config` its settings;
:mod:`~motionid.exo.personalise` fits them to a wearer's walking; :mod:`~motionid.exo.replay` and
:mod:`~motionid.exo.swing_sim` test it against recorded walking; :mod:`~motionid.exo.codegen`
writes and compiles the same step in C.
"""
