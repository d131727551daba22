"""Reproducing the papers' experiments in simulation: record, learn, evaluate, report.

Every experiment has one shape (:class:`.base.Experiment`): a name, a title, sizes, a run
from a context and a size to a typed, versioned result (:class:`.base.Result`), and its
figures and report section from that result alone.  :mod:`.registry` lists them; :mod:`.store`
keeps their results (docs/results/); :mod:`.report` assembles docs/results.md; the commentary
is Markdown in ``notes/`` whose numbers are fields of the results (:mod:`.prose`); the papers'
own figures are one table (:mod:`.papers`).  The studies: :mod:`.imitation` (HIL-MT's
protocol in simulation), :mod:`.real` (on HIL-MT's authors' real traces), :mod:`.hrl` (the
transfer with HAC of *Transfer of Hierarchical Reinforcement Learning Structures for Robotic
Manipulation Tasks*, run by run).
"""
