"""The paper's parameter sets (Table fitting_param, a_cc from Table potential_param)."""
from contactlaws import ParameterSetSpec

_PAPER = ("Mokhalingam, Gupta & Sauer, Phys. Rev. B 109, 035435 (2024), Table fitting_param; "
          "fitted to rigid-calibration MD with the {} interlayer potential")

PAPER_SETS = {
    "LJ": dict(p01=5.8646, g01=0.3376, p02=4.404e6, g02=1.875e-2, a_cc=0.1397),
    "KC": dict(p01=5.6448, g01=0.3410, p02=3.306e4, g02=3.140e-2, a_cc=0.1397),
    "Lebedeva": dict(p01=4.9625, g01=0.3460, p02=3.985e4, g02=3.160e-2, a_cc=0.1397),
}

POTENTIAL_NAMES = {"LJ": "Lennard-Jones (sigma 3.4 A, epsilon 2.8437 meV)",
                   "KC": "Kolmogorov-Crespi (Ouyang et al. 2018 constants)",
                   "Lebedeva": "Lebedeva et al. 2011"}


def parameter_sets() -> list[ParameterSetSpec]:
    return [ParameterSetSpec(law="mgs2024", name=name, values=values,
                             source=_PAPER.format(POTENTIAL_NAMES[name]),
                             description=f"paper fit to {POTENTIAL_NAMES[name]}")
            for name, values in PAPER_SETS.items()]
