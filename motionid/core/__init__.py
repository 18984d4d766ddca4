"""The family-agnostic engine: decision-vector layout, solver options, the IPOPT run of one
start, the multistart runner, solutions and identification results.

A *family* (standing balance, walking) supplies a problem description and a ``transcribe``
function that turns it into a :class:`~motionid.core.transcribed.TranscribedNLP`; everything
after that (starts in forked workers, hard timeouts, the stall watchdog, checkpoints, failures
as data, agreement between starts, result files) is shared. See ``docs/architecture.md``.
"""
