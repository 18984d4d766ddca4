"""Lab processing: from measured signals to the inputs of identification.

One module per step, each importable on its own (nothing is re-exported here):

- :mod:`motionid.lab.signals`: zero-lag filters, noise generators, platform perturbations;
- :mod:`motionid.lab.markers`: marker gaps (report, fill), sagittal angles, platform motion;
- :mod:`motionid.lab.marker_maps`: which labels are which body points (HBM, Plug-in-Gait, YAML);
- :mod:`motionid.lab.resampling`: tables on a uniform time grid, marker gaps kept;
- :mod:`motionid.lab.standing_recording`: a marker table to a standing recording (frame, map,
  angles, platform input and its sign, body from the trial's meta file);
- :mod:`motionid.lab.inverse_dynamics`: 2-D inverse dynamics of the sagittal legs;
- :mod:`motionid.lab.inertial`: force-plate inertial (artefact) compensation;
- :mod:`motionid.lab.gait_events`: heel strikes, toe offs, gait cycles, phase timeline;
- :mod:`motionid.lab.emg`: EMG envelopes and comparison of conditions over gait cycles.
"""
