"""The tuner: gains and envelopes that hold, for an arm, a task, a loop rate and a plant.

- `screen`: the fast checks (range, noise floor, contact, torque and rate limits, the
  linearised sampled loop) that reject a candidate before it is simulated;
- `linear_loop`: the sampled closed loop linearised at one state;
- `noise_floor`: the smallest ρ∞ the sensors permit;
- `sampling_bound`: a sufficient sampling-period bound for the linearised velocity loop;
- `envelope_fit`: the tightest envelope a recorded error trace fits;
- `trial_run`: one simulated trial, judged against the margin;
- `options`: how to tune; `preparation`: the scenario as the tuner runs it, its corners;
- `damping`: the ladders of D; `generation`: candidates screened stage by stage;
- `search`: the envelope search of one gain set;
- `tuner`: `tune`, the whole search; `report`: its output files.
"""

from .candidate import Candidate, EnvelopeChoice
from .options import TuneOptions
from .tuner import TuneResult, tune

__all__ = ["Candidate", "EnvelopeChoice", "TuneOptions", "TuneResult", "tune"]
