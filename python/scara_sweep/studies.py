"""The studies the command line knows by name: ``--monte-carlo [N]``.

**The Monte-Carlo robustness study** (``python -m scara_sweep --monte-carlo [N]``,
``cargo xtask sweep --monte-carlo [N]``; docs/sweeps.md): how the paper's IMC, designed on
the nominal model, performs when the real arm is not the nominal one. N samples (default
10⁶) of the plant's uncertain parameters, the controller's model left at its nominal values
(its own ``controller.m1`` … are not touched): the paper's scenario (the 30° step of joint 1
at 0.1 s, 1 s at h = 1 ms), IMC, a fixed seed, into ``<out>/monte-carlo``, resuming by
default (the same command after an interruption goes on).

The parameters (nominal values from the paper, as the plant's start values):

- the link masses ``m1`` (0.08 kg) and ``m2`` (0.064 kg), uniform within ±30 %: what a
  link carries (a gripper, a payload, cables) is the least known part of an arm, and a
  uniform spread says "anywhere in the range" without favouring the nominal value;
- motor 1's viscous friction ``f1`` (0.002 kg·m²/s), uniform within ±50 %: friction moves
  with temperature, lubrication and wear more than any geometric quantity;
- the joint-to-centre-of-gravity distances ``l1`` (0.07 m) and ``l2`` (0.056 m), normal
  with a standard deviation of 1 %: machined dimensions scatter around their drawing value
  with small, symmetric errors (a draw past 3σ, 3 %, is one in 370).

Motor inertias ``h1``, ``h2`` and the friction of joint 2 stay nominal: a datasheet gives
the rotor inertias closely, and fewer parameters keep the histograms readable.
"""

from __future__ import annotations

#: The uniform parameters of the Monte-Carlo study: name -> (low, high).
MONTE_CARLO_UNIFORM: dict[str, tuple[float, float]] = {
    "plant.m1": (0.056, 0.104),     # 0.08 kg ± 30 %
    "plant.m2": (0.0448, 0.0832),   # 0.064 kg ± 30 %
    "plant.f1": (0.001, 0.003),     # 0.002 kg·m²/s ± 50 %
}
#: The normal parameters of the Monte-Carlo study: name -> (mean, standard deviation).
MONTE_CARLO_NORMAL: dict[str, tuple[float, float]] = {
    "plant.l1": (0.07, 0.0007),     # 0.07 m, σ = 1 %
    "plant.l2": (0.056, 0.00056),   # 0.056 m, σ = 1 %
}
#: The study's seed of ``numpy.random.default_rng``.
MONTE_CARLO_SEED = 30
#: Its sample count without N.
MONTE_CARLO_SAMPLES = 1_000_000
#: Its directory under the output directory.
MONTE_CARLO_DIR = "monte-carlo"
