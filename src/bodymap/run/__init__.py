"""One run, whatever the command: options -> factory -> session -> recorder -> files.

* :mod:`bodymap.run.options`: the typed, validated options of a run;
* :mod:`bodymap.run.factory`: builds the world, the controller and the subgoals from them;
* :mod:`bodymap.run.session`: the loop and when it ends;
* :mod:`bodymap.run.recorder`: the per-step readings into arrays, and the run folder.
"""
